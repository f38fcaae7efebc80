#pragma once
// What a planner was asked in flight: a decorator that keeps, every `every`-th request, the state
// it planned from and the depth frame it saw, then passes the request on. Closed-loop training
// (saga/train/closed_loop.hpp) flies a network through it and trains on the states its own
// choices led to (DAgger, with the training cost as the teacher).
#include <memory>
#include <string>
#include <vector>

#include "saga/plan/planner.hpp"
#include "saga/world/camera.hpp"

namespace saga::sim {

struct PlannedState {
  double time_s = 0.0;                     // the request's time (NaN where it had none)
  Vec3 position_world = Vec3::Zero();      // where the plan started
  Mat3 R_wb = Mat3::Identity();
  Vec3 velocity_body = Vec3::Zero();       // m/s
  Vec3 accel_body = Vec3::Zero();          // m/s^2
  Vec3 goal_body = Vec3::UnitX();          // m
  world::DepthImage depth;                 // the frame as the planner got it
};

class RecordingPlanner final : public plan::Planner {
 public:
  // Keeps requests 0, every, 2 every, ... of each flight (counted from reset()) in `out`, which
  // must outlive the planner; throws saga::Error for a null base or output or every < 1.
  RecordingPlanner(std::unique_ptr<plan::Planner> base, int every, std::vector<PlannedState>* out);

  plan::PlanResult plan(const plan::PlanRequest& request) override;
  std::string name() const override { return base_->name(); }
  void reset() override;

 private:
  std::unique_ptr<plan::Planner> base_;
  int every_;
  std::vector<PlannedState>* out_;
  long long count_ = 0;  // requests of this flight
};

}  // namespace saga::sim
