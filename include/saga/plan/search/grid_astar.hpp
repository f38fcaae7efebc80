#pragma once
// A* on the occupancy grid (Ego-planner's path search for a colliding stretch, docs/reference.md):
// 26-connected cells of the map's box, the Euclidean step cost and the Euclidean distance as the
// (consistent) heuristic, blocked cells (occupied after inflation) avoided, unknown ones free.
#include <optional>
#include <vector>

#include "saga/mapping/occupancy_map.hpp"

namespace saga::plan {

struct GridSearchLimits {
  int max_expansions = 200000;  // cells expanded before giving up
  double time_limit_s = 0.2;    // Ego-planner's limit
};

// The cells of a shortest 26-connected path from `start` to `goal` (both included) through
// unblocked cells of the box; nullopt when either end is blocked or outside the box, when no
// path exists, or when a limit is reached first.
std::optional<std::vector<mapping::Cell>> grid_astar(const mapping::OccupancyMap& map, const mapping::Cell& start,
                                                     const mapping::Cell& goal, const GridSearchLimits& limits = {});

}  // namespace saga::plan
