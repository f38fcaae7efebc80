#pragma once
// The benchmark's figures: success rate against speed per planner, and a top view of one map
// with every planner's path.
#include <string>
#include <vector>

#include "saga/bench/evaluation.hpp"
#include "saga/world/map.hpp"

namespace saga::bench {

void write_success_rate_png(const std::vector<EpisodeRecord>& records, const std::string& path);
// Paths of `episode` at `speed`, one colour per planner, over the map they flew.
void write_trajectories_png(const std::vector<EpisodeRecord>& records, const world::MapSpec& map, double speed,
                            int episode, const std::string& path);

}  // namespace saga::bench
