#pragma once
// A diagnostic wrapper: keeps another planner's candidates but ranks them by the training cost J
// on the simulator's true obstacle distances instead of the predicted scores. Flying
// "saga+oracle" against "saga" separates the two things a learned planner must get right: the
// candidate trajectories it regresses and the scores it ranks them by.
#include <memory>

#include "saga/core/decode.hpp"
#include "saga/core/trajectory_cost.hpp"
#include "saga/plan/planner.hpp"

namespace saga::plan {

class OracleScoredPlanner : public Planner {
 public:
  // `training_limits` and `weights`: the speed and weights at which the base planner was trained;
  // `speed_mps`: the flight speed of the base planner (0 = the training speed).
  OracleScoredPlanner(std::unique_ptr<Planner> base, const MotionLimits& training_limits, const CostWeights& weights,
                      double speed_mps);
  PlanResult plan(const PlanRequest& request) override;
  std::string name() const override { return base_->name() + "+oracle"; }
  void reset() override { base_->reset(); }

 private:
  std::unique_ptr<Planner> base_;
  CostWeights weights_;
  double ratio_ = 1.0;
};

}  // namespace saga::plan
