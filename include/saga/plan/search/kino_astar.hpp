#pragma once
// Fast-planner's kinodynamic A* (Zhou et al. 2019; docs/reference.md, Fast-planner) on a double integrator:
// states (p, v), inputs u in {-a, -a/2, 0, a/2, a}^3 held for tau (the first expansion holds the
// current acceleration for k/20 x 0.8 s, k = 1..20), edge cost (|u|^2 + w_time) tau, the heuristic
// lambda_heu x min_T J(T) of the closed-form double-integrator cost (double_integrator_cost), a
// 0.1 m grid of nodes with duplicates pruned by cell, every primitive checked against the map
// (blocked cells, per-axis speed limit), and a search that ends 7 m from the start (the horizon)
// or near the goal, where it tries the analytic one-shot to the goal at rest. A start inside the
// inflation of an obstacle may leave it: samples within the inflation of the start are not checked.
#include <optional>
#include <vector>

#include "saga/core/types.hpp"
#include "saga/mapping/occupancy_map.hpp"

namespace saga::plan {

struct KinoSearchOptions {
  double max_vel_mps = 3.0;   // per axis
  double max_acc_mps2 = 2.0;  // per axis: the inputs' magnitude
  double tau_s = 0.6;
  double init_max_tau_s = 0.8;
  double w_time = 10.0;
  double lambda_heu = 5.0;
  double horizon_m = 7.0;
  double goal_tolerance_m = 2.0;  // "near the goal": the one-shot is tried from here (Fast-planner: 1 m, which a
                                  // greedy search with 0.6 s primitives rarely meets with a feasible shot)
  int max_expansions = 20000;
};

// The cost of the optimal double-integrator path from (p0, v0) to (p1, v1) in time T: the
// acceleration energy 12|dp|^2/T^3 - 12 (v0+v1).dp/T^2 + 4 (|v0|^2 + v0.v1 + |v1|^2)/T plus
// w_time T, dp = p1 - p0.
double double_integrator_cost(const Vec3& p0, const Vec3& v0, const Vec3& p1, const Vec3& v1, double T, double w_time);
// Its minimum over T > 0 (the positive roots of w T^4 + c3 T^2 + c2 T + c1), and the T that gives it.
double double_integrator_min_cost(const Vec3& p0, const Vec3& v0, const Vec3& p1, const Vec3& v1, double w_time,
                                  double* best_T = nullptr);

struct KinoPath {
  std::vector<State> samples;  // every sample_dt along the path, from the start
  double sample_dt = 0.0;
  bool reached_goal = false;   // ended with the one-shot at the goal (else at the horizon)
  int expansions = 0;
};

// The searched path from the start state to `goal` (at rest), sampled every `sample_dt`; nullopt
// when no path exists within the limits (the open set runs out, or max_expansions).
std::optional<KinoPath> kino_astar(const mapping::OccupancyMap& map, const State& start, const Vec3& goal,
                                   const KinoSearchOptions& options, double sample_dt = 0.05);

}  // namespace saga::plan
