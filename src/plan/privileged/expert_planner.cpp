#include "saga/plan/privileged/expert_planner.hpp"

#include <chrono>
#include <cmath>
#include <limits>

#include "saga/core/error.hpp"
#include "saga/core/stopwatch.hpp"
#include "saga/plan/speed_scale.hpp"

namespace saga::plan {

ExpertPlanner::ExpertPlanner(const ExpertPlannerOptions& options) : options_(options), lattice_(options.lattice) {
  if (options_.refine_steps < 1 || options_.radius_u.empty() || options_.speed_u.empty())
    throw error("expert planner needs at least one refinement step, radius and speed");
  const SpeedScale scale = SpeedScale::of(options_.limits, options_.speed_mps);
  ratio_ = scale.ratio;
  limits_ = scale.limits;
  horizon_train_s_ = horizon_s(options_.lattice, options_.limits);
  horizon_s_ = horizon_train_s_ / ratio_;
}

PlanResult ExpertPlanner::plan(const PlanRequest& r) {
  const auto t0 = std::chrono::steady_clock::now();
  if (r.world == nullptr) throw error("the expert planner needs the simulator's world (PlanRequest::world)");
  validate(r, 0, 0);  // the expert reads the world, not the depth image
  const world::World& world = *r.world;
  const auto distance = [&world](const Vec3& p) { return world.distance(p); };

  // Rank at the training speed, as the network was trained: the state scaled back by the ratio.
  State start_train;
  start_train.velocity = r.velocity_body / ratio_;
  start_train.acceleration = r.accel_body / (ratio_ * ratio_);
  State start;
  start.velocity = r.velocity_body;
  start.acceleration = r.accel_body;
  const CostWeights& w = options_.weights;
  const int n = options_.refine_steps;
  PlanResult result;
  result.candidates.resize(static_cast<size_t>(lattice_.size()));
  double best_total = std::numeric_limits<double>::infinity();
  for (int i = 0; i < lattice_.size(); ++i) {
    Candidate& best = result.candidates[static_cast<size_t>(i)];
    best.anchor = i;
    best.score = std::numeric_limits<double>::infinity();
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b)
        for (double ur : options_.radius_u)
          for (double us : options_.speed_u) {
            AnchorOutput u = AnchorOutput::Zero();
            u(0) = n == 1 ? 0.0 : -1.0 + 2.0 * a / (n - 1);
            u(1) = n == 1 ? 0.0 : -1.0 + 2.0 * b / (n - 1);
            u(2) = ur;
            u(3) = us;
            const State end = decode_anchor(lattice_.anchor(i), u, options_.lattice, options_.limits);
            const Quintic q(start_train, end, horizon_train_s_);
            // The distance-free terms first: they bound J from below, so a candidate already
            // dearer than this anchor's best needs no distance queries.
            const TrajectoryCost motion = motion_cost(q, r.goal_body, w);
            if (motion.total >= best.score) continue;
            const double total = motion.total + obstacle_terms(q, r.R_wb, r.position_world, w, distance).weighted(w);
            if (total < best.score) {
              best.score = total;
              best.terminal_body = decode_anchor(lattice_.anchor(i), u, options_.lattice, limits_);
            }
          }
    best.trajectory = Quintic(start, best.terminal_body, horizon_s_);
    if (best.score < best_total) {
      best_total = best.score;
      result.chosen = i;
    }
  }
  if (result.chosen < 0) result.status = PlanStatus::kNoFeasibleCandidate;
  result.latency_ms = ms_since(t0);
  return result;
}

}  // namespace saga::plan
