#pragma once
// Ego-planner's trajectory optimisation (Zhou et al. 2021, ZJU-FAST-Lab/ego-planner): a uniform cubic
// B-spline whose control points are pushed out of obstacles by {p, v} pairs and smoothed,
// without an ESDF.
//
// For each colliding stretch of the curve, A* on the grid from the last free control point
// before it to the first free one after it; each control point q_i of the stretch gets a pair:
// the plane through q_i with normal q_{i+1} - q_{i-1} meets the A* path at s, v = unit(s - q_i),
// p = the obstacle's surface stepping from s towards q_i. The cost of the free control points
// (all but the three at each end, which hold the start and end states) is
//   smoothness  sum |q_{i+3} - 3 q_{i+2} + 3 q_{i+1} - q_i|^2
//   collision   sum over pairs of j(c), c = sf - (q_i - p).v: 0 for c <= 0, c^3 below sf,
//               3 sf c^2 - 3 sf^2 c + sf^3 above
//   feasibility per axis (|v| - v_max)^2 / ts^2 beyond v_max, (|a| - a_max)^2 beyond a_max, of
//               the velocity and acceleration control points
// weighted and minimised by L-BFGS (liblbfgs, More-Thuente line search). Rebound: collisions
// the optimised curve still has add pairs, and it is optimised again (at most max_rebounds
// times). Refine: where the limits are exceeded by more than 5%, the knot span is stretched by
// max(v / v_max, sqrt(a / a_max)), which keeps the path and meets the limits.
#include <string>
#include <vector>

#include "saga/core/bspline.hpp"
#include "saga/mapping/occupancy_map.hpp"
#include "saga/plan/classical/options.hpp"
#include "saga/plan/search/grid_astar.hpp"

namespace saga::plan {

struct ObstaclePair {
  Vec3 p;  // on the obstacle's surface
  Vec3 v;  // unit, from the obstacle towards free space
};

struct OptimiseResult {
  bool ok = false;            // collision-free (on the map) and within the limits
  UniformBspline spline;      // the optimised curve (the last one tried when not ok)
  int rebounds = 0;           // optimisations after the first
  int iterations = 0;         // L-BFGS iterations, all optimisations
  double search_ms = 0.0;     // A* and pairs
  double optimise_ms = 0.0;   // L-BFGS
  std::string why;            // what failed, when not ok
};

class EgoOptimizer {
 public:
  EgoOptimizer(const EgoOptions& options, const mapping::OccupancyMap& map);

  // The rebound loop and the refinement, from an initial curve of at least 7 control points.
  OptimiseResult optimise(const UniformBspline& initial);

  // The weighted cost of control points `q` (knot span ts) under the current pairs, and its
  // gradient with respect to every control point (zero for the fixed ones) when asked.
  double cost(const std::vector<Vec3>& q, double ts, std::vector<Vec3>* gradient) const;
  // Finds the colliding stretches of `q`'s curve and gives their control points pairs; returns
  // the number of stretches, or -1 when A* found no way around one.
  int add_pairs(const std::vector<Vec3>& q, double ts);
  // Whether the curve passes through a blocked cell (samples at most half a cell apart).
  bool collides(const UniformBspline& b) const;
  const std::vector<std::vector<ObstaclePair>>& pairs() const { return pairs_; }

 private:
  EgoOptions options_;
  const mapping::OccupancyMap& map_;
  std::vector<std::vector<ObstaclePair>> pairs_;  // per control point
};

}  // namespace saga::plan
