#pragma once
// Planners for the simulator and benchmark tests.
#include <algorithm>

#include "saga/core/quintic.hpp"
#include "saga/plan/planner.hpp"
#include "saga/world/geometric_world.hpp"

namespace saga::sim::testing {

// The 80 x 40 x 6 m region with nothing in it, a flight along x from (-35, 0) to (35, 0) at 1.5 m.
inline world::MapSpec open_map() {
  world::MapSpec m;
  m.bounds = {Vec3(-40, -20, 0), Vec3(40, 20, 6)};
  m.start = Vec3(-35, 0, 1.5);
  m.goal = Vec3(35, 0, 1.5);
  return m;
}

// A world with no obstacles and no ground, 200 m wide and 20 m high around the origin.
inline world::GeometricWorld open_world() {
  world::MapSpec m;
  m.bounds = {Vec3(-100, -100, 0), Vec3(100, 100, 20)};
  m.ground = false;
  return world::GeometricWorld(m);
}

// Test planners: one heads for the goal at a given speed (from the state it is given); a
// scripted one flies a fixed body-frame direction at constant speed, whatever the state.
class GoalPlanner final : public plan::Planner {
 public:
  explicit GoalPlanner(double speed) : speed_(speed) {}
  GoalPlanner(double speed, const Vec3& scripted_direction) : speed_(speed), scripted_(true), dir_(scripted_direction) {}
  plan::PlanResult plan(const plan::PlanRequest& r) override {
    const double T = 2.0;
    State start, end;
    if (scripted_) {
      start.velocity = speed_ * dir_;
      end.position = speed_ * T * dir_;
      end.velocity = speed_ * dir_;
    } else {
      start.velocity = r.velocity_body;
      start.acceleration = r.accel_body;
      const Vec3 dir = r.goal_body.normalized();
      const double reach = std::min(speed_ * T, r.goal_body.norm());
      end.position = reach * dir;
      end.velocity = reach < speed_ * T ? Vec3(Vec3::Zero()) : Vec3(speed_ * dir);
    }
    plan::PlanResult res;
    plan::Candidate c;
    c.anchor = 7;
    c.terminal_body = end;
    c.trajectory = Quintic(start, end, T);
    res.candidates.push_back(c);
    res.chosen = 0;
    res.latency_ms = 0.01;
    return res;
  }
  std::string name() const override { return "goal"; }

 private:
  double speed_;
  bool scripted_ = false;
  Vec3 dir_ = Vec3::UnitX();
};

// A planner that fails as a network with NaN weights does, from its `fail_from`-th call on.
class FailingPlanner final : public plan::Planner {
 public:
  explicit FailingPlanner(int fail_from = 0) : fail_from_(fail_from), ok_(2.0) {}
  plan::PlanResult plan(const plan::PlanRequest& r) override {
    if (calls_++ < fail_from_) return ok_.plan(r);
    plan::PlanResult res;
    res.status = plan::PlanStatus::kPlannerError;
    res.error = "the network's output is not finite (NaN or inf)";
    return res;
  }
  void reset() override { calls_ = 0; }
  std::string name() const override { return "failing"; }

 private:
  int fail_from_, calls_ = 0;
  GoalPlanner ok_;
};

}  // namespace saga::sim::testing
