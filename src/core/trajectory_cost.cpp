#include "saga/core/trajectory_cost.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "saga/core/error.hpp"

namespace saga {

CostWeights read_cost_weights(const Config& config) {
  CostWeights w;
  SectionReader(config.section("cost"), config.source() + ": cost")
      .field("smoothness", w.smoothness)
      .field("acceleration", w.acceleration)
      .field("safety", w.safety)
      .field("goal", w.goal)
      .field("goal_lateral", w.goal_lateral)
      .field("safety_d0_m", w.safety_d0_m)
      .field("safety_sigma_m", w.safety_sigma_m)
      .field("ceiling_m", w.ceiling_m)
      .field("safety_samples", w.safety_samples)
      .field("barrier", w.barrier)
      .field("barrier_m", w.barrier_m)
      .field("traj", w.traj)
      .field("score", w.score)
      .field("score_ranking", w.score_ranking)
      .field("ranking_temperature", w.ranking_temperature)
      .field("score_objective", w.score_objective)
      .field("score_collision_m", w.score_collision_m)
      .finish();
  if (w.score_objective != "regression" && w.score_objective != "collision_first" && w.score_objective != "both")
    throw error(config.source(), ": cost.score_objective must be regression, collision_first or both, got '",
                w.score_objective, "'");
  if (!(w.score_collision_m >= 0.0) || !std::isfinite(w.score_collision_m))
    throw error(config.source(), ": cost.score_collision_m must be finite and >= 0, got ", w.score_collision_m);
  if (!(w.score_ranking >= 0.0) || !std::isfinite(w.score_ranking))
    throw error(config.source(), ": cost.score_ranking must be finite and >= 0 (0 = none), got ", w.score_ranking);
  if (!(w.ranking_temperature > 0.0) || !std::isfinite(w.ranking_temperature))
    throw error(config.source(), ": cost.ranking_temperature must be finite and > 0, got ", w.ranking_temperature);
  if (w.safety_samples < 1) throw error(config.source(), ": cost.safety_samples must be >= 1");
  if (!(w.ceiling_m >= 0.0)) throw error(config.source(), ": cost.ceiling_m must be >= 0 (0 = no ceiling)");
  if (!(w.safety_sigma_m > 0.0)) throw error(config.source(), ": cost.safety_sigma_m must be > 0");
  if (!(w.goal_lateral >= 0.0) || !std::isfinite(w.goal_lateral))
    throw error(config.source(), ": cost.goal_lateral must be finite and >= 0 (0 = none), got ", w.goal_lateral);
  if (!(w.barrier >= 0.0) || !std::isfinite(w.barrier)) throw error(config.source(), ": cost.barrier must be >= 0 (0 = none)");
  if (!(w.barrier_m > 0.0) || !std::isfinite(w.barrier_m)) throw error(config.source(), ": cost.barrier_m must be > 0");
  return w;
}

namespace {
double smooth_l1(double x, double y) {  // LibTorch's default, beta = 1
  const double d = std::abs(x - y);
  return d < 1.0 ? 0.5 * d * d : d - 0.5;
}
}  // namespace

TrajectoryCost motion_cost(const Quintic& body, const Vec3& goal_body, const CostWeights& w) {
  const double gn = goal_body.norm();
  if (!(gn > 0.0) || !std::isfinite(gn)) throw error("trajectory cost: the goal must be finite and away from the vehicle");
  TrajectoryCost c;
  c.smoothness = body.jerk_integral();
  c.acceleration = body.acceleration_integral();
  const Vec3 g_hat = goal_body / gn, end = body.position(body.duration());
  const double along = end.dot(g_hat);
  c.goal = smooth_l1(along, gn);
  c.goal_lateral = (end - along * g_hat).norm();
  c.total = w.smoothness * c.smoothness + w.acceleration * c.acceleration +
            w.goal * (c.goal + w.goal_lateral * c.goal_lateral);
  return c;
}

ObstacleTerms obstacle_terms(const Quintic& body, const Mat3& R_wb, const Vec3& position, const CostWeights& w,
                             const std::function<double(const Vec3&)>& distance) {
  const double T = body.duration();
  ObstacleTerms o;
  double closest = std::numeric_limits<double>::infinity();
  for (int k = 1; k <= w.safety_samples; ++k) {
    const Vec3 p = R_wb * body.position(T * k / w.safety_samples) + position;
    const double d = w.ceiling_m > 0.0 ? std::min(distance(p), w.ceiling_m - p.z()) : distance(p);
    o.safety += std::exp(-(d - w.safety_d0_m) / w.safety_sigma_m);
    closest = std::min(closest, d);
  }
  o.safety /= w.safety_samples;
  const double gap = std::max(0.0, w.barrier_m - closest) / w.barrier_m;
  o.barrier = gap * gap;
  return o;
}

double safety_cost(const Quintic& body, const Mat3& R_wb, const Vec3& position, const CostWeights& w,
                   const std::function<double(const Vec3&)>& distance) {
  return obstacle_terms(body, R_wb, position, w, distance).safety;
}

TrajectoryCost trajectory_cost(const Quintic& body, const Vec3& goal_body, const Mat3& R_wb, const Vec3& position,
                               const CostWeights& w, const std::function<double(const Vec3&)>& distance) {
  TrajectoryCost c = motion_cost(body, goal_body, w);
  const ObstacleTerms o = obstacle_terms(body, R_wb, position, w, distance);
  c.safety = o.safety;
  c.barrier = o.barrier;
  c.total += o.weighted(w);
  return c;
}

}  // namespace saga
