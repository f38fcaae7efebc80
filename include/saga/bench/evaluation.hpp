#pragma once
// The closed-loop benchmark (the pillars protocol of docs/benchmark.md): planners x speeds x seeded maps, the
// same maps for every planner, episodes in parallel, deterministic for a seed, resumable from its
// journal (src/bench/journal.hpp). Its records are in saga/bench/episode_record.hpp, its tables
// in saga/bench/tables.hpp.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "saga/core/config.hpp"
#include "saga/plan/planner.hpp"
#include "saga/bench/episode_record.hpp"
#include "saga/bench/tables.hpp"
#include "saga/sim/episode.hpp"
#include "saga/sim/simulator.hpp"
#include "saga/world/generators.hpp"

namespace saga::bench {

struct EvalConfig {
  std::vector<std::string> planners{"saga", "saga-noppe", "yopo"};
  std::vector<double> speeds{2, 3, 4};
  int episodes = 50;
  std::uint64_t seed = 1000;   // episode e flies the pillar map of seed + e
  int threads = 0;             // 0 = all cores
  int shard_index = 0, shard_count = 1;  // this run does the episodes with index % count == shard
  // Resumable runs: when set, every flown episode is appended to this JSONL file as it ends, and
  // the episodes a journal of the same `journal_identity` already holds are taken from it, not
  // flown again (a run killed at any point, even by kill -9, continues where it stopped). A
  // journal of another identity is refused.
  std::string journal_path;
  std::string journal_identity;
};

// Makes a planner by name for a speed (one per worker thread).
using PlannerFactory = std::function<std::unique_ptr<plan::Planner>(const std::string& name, double speed)>;

struct EvalProgress {
  int done = 0, total = 0;
  double elapsed_s = 0;
};

// The flight's part of a record (outcome, metrics, counts, the 5 Hz path) from an episode flown
// with `episode`: what run_evaluation and the Python environment both record.
void record_flight(const sim::EpisodeResult& flight, const sim::EpisodeConfig& episode, EpisodeRecord& record);

// How the benchmark flies one of its episodes, read once from a configuration: the simulator
// (sections episode, camera, quadrotor, controller) and the pillar maps. run_evaluation flies
// every episode through it, and the replay pages fly a recorded one again through it.
struct EpisodeSetup {
  explicit EpisodeSetup(const Config& sim_config);
  // The pillar map of `map_seed`.
  world::MapSpec map(std::uint64_t map_seed) const;
  // A flight of `planner` at `speed` through `map` (the map of map()), `observer` on its plans.
  sim::EpisodeResult fly(plan::Planner& planner, double speed, const world::MapSpec& map,
                         const sim::PlanObserver& observer = {}) const;
  const sim::EpisodeConfig& episode() const { return simulator.config().episode; }

  sim::Simulator simulator;
  world::PillarsConfig pillars;
};

std::vector<EpisodeRecord> run_evaluation(const EvalConfig& config, const Config& sim_config,
                                          const PlannerFactory& factory,
                                          const std::function<void(const EvalProgress&)>& progress = {});

}  // namespace saga::bench
