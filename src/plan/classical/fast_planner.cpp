#include "saga/plan/classical/fast_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "saga/core/stopwatch.hpp"
#include "saga/mapping/local_esdf.hpp"
#include "saga/plan/classical/map_checks.hpp"
#include "saga/plan/search/kino_astar.hpp"

namespace saga::plan {

FastPlanner::FastPlanner(const FastOptions& options, const mapping::OccupancyConfig& map, const world::CameraConfig& camera)
    : ClassicalPlanner(replan_rules(options), map, camera), options_(options) {
  options_.validate();
}

std::optional<UniformBspline> FastPlanner::replan(const Vec3& p, const Vec3& v, const Vec3& a, const Vec3& goal,
                                                  PlanResult& result) {
  const auto ts0 = std::chrono::steady_clock::now();
  KinoSearchOptions k;
  k.max_vel_mps = options_.max_vel_mps;
  k.max_acc_mps2 = options_.max_acc_mps2;
  k.tau_s = options_.tau_s;
  k.w_time = options_.w_time;
  k.lambda_heu = options_.lambda_heu;
  k.horizon_m = options_.horizon_m;
  k.max_expansions = options_.max_expansions;
  State start;
  start.position = p;
  start.velocity = v;
  start.acceleration = a;
  const double ts = options_.control_spacing_m / options_.max_vel_mps;
  const auto path = kino_astar(map(), start, goal, k, ts);
  result.parts.search_ms += ms_since(ts0);
  if (!path || path->samples.size() < 3) return std::nullopt;
  const auto to0 = std::chrono::steady_clock::now();
  std::vector<Vec3> points;
  Vec3 lo = path->samples.front().position, hi = lo;
  for (const State& s : path->samples) {
    points.push_back(s.position);
    lo = lo.cwiseMin(s.position);
    hi = hi.cwiseMax(s.position);
  }
  const UniformBspline initial = UniformBspline::fit(points, path->sample_dt, v, path->samples.back().velocity, a,
                                                     path->samples.back().acceleration);
  // The ESDF around the path (a metre beyond it), the optimisation on it.
  const world::Aabb region{lo - Vec3::Constant(1.0), hi + Vec3::Constant(1.0)};
  mapping::LocalEsdf esdf;
  esdf.compute(map(), &region, 2.0);
  const FastOptimizer optimizer(options_, esdf);
  const UniformBspline b = optimizer.optimise(initial);
  result.parts.optimise_ms += ms_since(to0);
  // Refused when it still passes a blocked cell (samples half a cell apart; near a start inside
  // the inflation, as the search, not checked); then the spline fitted to the searched path,
  // before the optimisation, is tried in its place.
  const double free_radius = map().blocked(p) ? map().config().inflation_m + map().config().resolution_m : 0.0;
  const auto clear = [&](const UniformBspline& s) {
    return !first_blocked(map(), s, 0.0, s.duration(), 2, p, free_radius).has_value();
  };
  if (clear(b)) return b;
  if (const UniformBspline fitted = optimizer.reallocate(initial); clear(fitted)) return fitted;
  return std::nullopt;
}

}  // namespace saga::plan
