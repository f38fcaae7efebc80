#include "saga/plan/classical/ego_planner.hpp"

#include <algorithm>
#include <cmath>

#include "saga/core/error.hpp"

namespace saga::plan {

EgoPlanner::EgoPlanner(const EgoOptions& options, const mapping::OccupancyConfig& map, const world::CameraConfig& camera)
    : ClassicalPlanner(replan_rules(options), map, camera), options_(options) {
  options_.validate();
}

std::optional<UniformBspline> EgoPlanner::replan(const Vec3& p, const Vec3& v, const Vec3& a, const Vec3& goal,
                                                 PlanResult& result) {
  const double vmax = options_.max_vel_mps;
  // The local target: on the line to the goal, moving on at full speed, or the goal at rest.
  const Vec3 to_goal = goal - p;
  const double L = to_goal.norm();
  State start, end;
  start.position = p;
  start.velocity = v;
  start.acceleration = a;
  if (L <= options_.local_target_m) {
    end.position = goal;
  } else {
    end.position = p + to_goal / L * options_.local_target_m;
    end.velocity = vmax * to_goal / L;
  }
  const double dist = (end.position - p).norm();
  if (!(dist > 1e-3)) return std::nullopt;
  const double cruise = dist / vmax;
  const double T = std::clamp(2 * dist / std::max(v.norm() + end.velocity.norm(), 1e-6), cruise, 4 * cruise + 1.0);
  const Quintic initial(start, end, T);
  const double ts = std::min(options_.control_spacing_m / vmax, T / 4);
  const UniformBspline b = UniformBspline::from_quintic(initial, ts);
  EgoOptimizer optimizer(options_, map());
  const OptimiseResult r = optimizer.optimise(b);
  result.parts.search_ms += r.search_ms;
  result.parts.optimise_ms += r.optimise_ms;
  if (!r.ok) return std::nullopt;
  return r.spline;
}

}  // namespace saga::plan
