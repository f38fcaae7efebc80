#include "saga/plan/privileged/oracle_scored_planner.hpp"

#include <chrono>
#include <cmath>
#include <limits>

#include "saga/core/error.hpp"
#include "saga/core/stopwatch.hpp"
#include "saga/plan/speed_scale.hpp"

namespace saga::plan {

OracleScoredPlanner::OracleScoredPlanner(std::unique_ptr<Planner> base, const MotionLimits& training_limits,
                                         const CostWeights& weights, double speed_mps)
    : base_(std::move(base)), weights_(weights) {
  if (!base_) throw error("the oracle-scored planner needs a base planner");
  ratio_ = SpeedScale::of(training_limits, speed_mps).ratio;
}

PlanResult OracleScoredPlanner::plan(const PlanRequest& r) {
  if (r.world == nullptr) throw error("the oracle-scored planner needs the simulator's world (PlanRequest::world)");
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult res = base_->plan(r);
  if (res.status != PlanStatus::kOk) return res;
  const world::World& world = *r.world;
  const auto distance = [&world](const Vec3& p) { return world.distance(p); };
  // Score at the training speed: q_train(t) = q(t / ratio), so v / ratio, a / ratio^2, T * ratio.
  const auto to_training = [this](State s) {
    s.velocity /= ratio_;
    s.acceleration /= ratio_ * ratio_;
    return s;
  };
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < res.candidates.size(); ++i) {
    Candidate& c = res.candidates[i];
    const Quintic& q = c.trajectory.quintic();
    const Quintic q_train(to_training(q.state(0.0)), to_training(q.state(q.duration())), q.duration() * ratio_);
    c.score = trajectory_cost(q_train, r.goal_body, r.R_wb, r.position_world, weights_, distance).total;
    if (c.score < best) {
      best = c.score;
      res.chosen = static_cast<int>(i);
    }
  }
  res.latency_ms += ms_since(t0);
  return res;
}

}  // namespace saga::plan
