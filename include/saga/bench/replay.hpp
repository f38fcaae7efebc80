#pragma once
// The 3D replay page of one episode (docs/replay.md): a recorder that keeps, at every plan, the
// candidates (world polylines), their scores, the chosen one, the plan's source and the depth frame,
// and a writer of one self-contained HTML file (three.js from web/, bundled at build time, and the
// episode's data as JSON) that opens offline in any browser.
#include <cstdint>
#include <string>
#include <vector>

#include "saga/bench/episode_record.hpp"
#include "saga/sim/episode.hpp"
#include "saga/world/map.hpp"
#include "saga/world/world.hpp"

namespace saga::bench {

struct ReplayOptions {
  int points_per_candidate = 8;     // samples of each candidate's path, its start and end included
  int depth_downsample = 2;          // depth frames kept at 1/this of the camera's width and height
  // The depth frames' share of the page: when every plan's frame would exceed it, every k-th plan
  // keeps its frame (the page shows the newest one kept); 0 keeps none.
  std::size_t max_depth_bytes = 1'200'000;
  double depth_range_m = 20.0;       // the frames' grey scale: white at 0 m to black here (and no hit)
  void validate() const;             // throws saga::Error naming the field and its range
};

// What the page says of the episode beside its data.
struct ReplayInfo {
  std::string title;        // the page's heading, e.g. "saga at 4 m/s, pillar map 1007"
  std::string planner;
  double speed_mps = 0.0;   // the tested speed (the path's colour scale)
  std::uint64_t map_seed = 0;
  double goal_radius_m = 1.5;
};

// One plan as the page draws it.
struct ReplayPlan {
  double time_s = 0.0;
  int chosen = 0;                          // index into this plan's candidates
  plan::PlanSource source = plan::PlanSource::kLattice;
  std::vector<plan::PlanSource> candidate_source;
  std::vector<int> candidate_anchor;       // lattice token or -1
  std::vector<float> score;                // NaN for a manoeuvre
  std::vector<Vec3> points;                // candidates x points_per_candidate, world
  std::vector<std::uint8_t> depth_png;     // the frame as an 8-bit PNG (near bright), may be empty
};

class ReplayRecorder {
 public:
  explicit ReplayRecorder(ReplayOptions options = {});
  // Hand this to sim::run_episode: it records every successful plan (it refers to this recorder,
  // which must outlive the flight).
  sim::PlanObserver observer();
  const std::vector<ReplayPlan>& plans() const { return plans_; }
  const ReplayOptions& options() const { return options_; }

 private:
  ReplayOptions options_;
  std::vector<ReplayPlan> plans_;
};

// The episode's data as the page reads it (JSON; the format is in docs/replay.md). `world` gives
// the clearance along the path (to the obstacles, the ground left out, as Min. Safety).
std::string replay_json(const ReplayRecorder& recorder, const world::MapSpec& map, const world::World& world,
                        const sim::EpisodeResult& flight, const ReplayInfo& info);

// Whether this build carries the page (node and npm found when it was configured).
bool replay_available();
// The page: the template with the episode's JSON inside. Throws saga::Error when this build has
// no template (it names how to get one).
std::string replay_html(const std::string& json);
// replay_html written atomically to `path` (its folder made).
void write_replay(const std::string& path, const std::string& json);

// One episode of a benchmark with its replay page, for the gallery.
struct ReplayEntry {
  EpisodeRecord record;   // as the benchmark recorded it
  std::string file;       // the page, relative to the gallery's folder
  std::string mismatch;   // "" when the replayed flight ended as the record says, else how it differs
};

// index.html of a replays folder: the benchmark's table (planner x speed, success and Min. Safety
// over `records`), each row linking its replayed episodes, then every replay with its outcome.
std::string replay_gallery_html(const std::vector<EpisodeRecord>& records, const std::vector<ReplayEntry>& replays,
                                const std::string& title);

// Which episodes `saga eval --replay SPEC` draws: "failures" (every record that is no success),
// "all", or episode numbers "3,7,12" (every planner and speed of each). Throws saga::Error naming
// a malformed SPEC; an empty result is no error.
std::vector<std::size_t> pick_replays(const std::vector<EpisodeRecord>& records, const std::string& spec);
// Throws the same for SPEC without records: what saga eval checks before it flies.
void validate_replay_spec(const std::string& spec);

}  // namespace saga::bench
