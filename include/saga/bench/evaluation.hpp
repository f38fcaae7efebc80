#pragma once
// The closed-loop benchmark (the pillars protocol of docs/benchmark.md): planners x speeds x seeded maps, the
// same maps for every planner, episodes in parallel, deterministic for a seed. Writes one JSON
// line per episode, results.csv and a table laid out like the paper's.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "saga/core/config.hpp"
#include "saga/plan/planner.hpp"
#include "saga/sim/episode.hpp"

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
  std::vector<Vec3> path;  // sampled at 5 Hz, for the figures
};

// Makes a planner by name for a speed (one per worker thread).
using PlannerFactory = std::function<std::unique_ptr<plan::Planner>(const std::string& name, double speed)>;

struct EvalProgress {
  int done = 0, total = 0;
  double elapsed_s = 0;
};

std::vector<EpisodeRecord> run_evaluation(const EvalConfig& config, const Config& sim_config,
                                          const PlannerFactory& factory,
                                          const std::function<void(const EvalProgress&)>& progress = {});

std::string to_json_line(const EpisodeRecord& r);
EpisodeRecord from_json_line(const std::string& line);  // throws saga::Error on a malformed line

// The paper's table: metrics by speed, planners as columns, success rate over all episodes and
// the other metrics averaged over successful ones; the best value of each row in bold.
std::string results_table_markdown(const std::vector<EpisodeRecord>& records);
std::string results_csv(const std::vector<EpisodeRecord>& records);

}  // namespace saga::bench
