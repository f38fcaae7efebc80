#pragma once
// The privileged expert: ranks a dense grid of candidates per anchor by the training cost J
// (saga/core/trajectory_cost.hpp) evaluated on the simulator's exact obstacle distance, and flies
// the cheapest. It is what the learned planners are trained to approximate, so its closed-loop
// results bound theirs from above and tell a weak network apart from a weak objective. It needs
// PlanRequest::world and the pose; on a vehicle there is no such thing.
#include "saga/core/anchor_lattice.hpp"
#include "saga/core/decode.hpp"
#include "saga/core/trajectory_cost.hpp"
#include "saga/plan/planner.hpp"

namespace saga::plan {

struct ExpertPlannerOptions {
  LatticeConfig lattice;
  MotionLimits limits;     // the training speed at which the cost weights are de-normalised
  CostWeights weights;
  double speed_mps = 0.0;  // flight speed (0 = the training speed), time scaling as the learned planners
  int refine_steps = 3;    // u0, u1 in linspace(-1, 1, n)
  std::vector<double> radius_u{-0.5, 0.0, 0.5, 1.0};  // u2: r = (u2 + 1) R
  std::vector<double> speed_u{0.3, 0.6, 0.9};         // u3: terminal speed along the anchor, / v_max
};

class ExpertPlanner : public Planner {
 public:
  explicit ExpertPlanner(const ExpertPlannerOptions& options);
  PlanResult plan(const PlanRequest& request) override;
  std::string name() const override { return "expert"; }

 private:
  ExpertPlannerOptions options_;
  AnchorLattice lattice_;
  MotionLimits limits_;  // at the flight speed
  double ratio_ = 1.0, horizon_train_s_ = 0.0, horizon_s_ = 0.0;
};

}  // namespace saga::plan
