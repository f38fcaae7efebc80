#pragma once
// One flown episode as the benchmark records it, and its JSON line (episodes.jsonl, the journal).
#include <cstdint>
#include <string>
#include <vector>

#include "saga/core/types.hpp"
#include "saga/sim/episode.hpp"

namespace saga::bench {

struct EpisodeRecord {
  std::string planner;
  double speed = 0;
  int episode = 0;
  std::uint64_t map_seed = 0;
  sim::EpisodeOutcome outcome = sim::EpisodeOutcome::kTimeout;
  sim::FlightMetrics metrics;
  double sim_time_s = 0, wall_s = 0;
  int plans = 0;
  int measured_starts = 0;  // plans started from the odometry (episode.plan_from)
  int dropped_frames = 0;   // frames that never reached the planner (sensors' latency part)
  int stalls = 0;           // escapes from a stall the guide began (+guide)
  std::vector<Vec3> path;  // sampled at 5 Hz, for the figures
};

std::string to_json_line(const EpisodeRecord& r);
EpisodeRecord from_json_line(const std::string& line);  // throws saga::Error on a malformed line

}  // namespace saga::bench
