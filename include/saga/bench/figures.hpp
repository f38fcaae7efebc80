#pragma once
// The benchmark's figures: success rate, Min. Safety, time and latency against speed per planner,
// and a top view of one map with every planner's path.
#include <string>
#include <vector>

#include "saga/bench/evaluation.hpp"
#include "saga/world/map.hpp"

namespace saga::bench {

// Success rate by speed per planner, with Wilson 95% intervals and the flights behind each point.
void write_success_rate_png(const std::vector<EpisodeRecord>& records, const std::string& path);
// DIR/min_safety.png, DIR/time.png and DIR/latency.png: the table's Min. Safety, Time
// Consumption (both over successful flights) and planning latency by speed per planner.
void write_metric_pngs(const std::vector<EpisodeRecord>& records, const std::string& dir);
// Paths of `episode` at `speed`, one colour per planner, over the map they flew.
void write_trajectories_png(const std::vector<EpisodeRecord>& records, const world::MapSpec& map, double speed,
                            int episode, const std::string& path);

}  // namespace saga::bench
