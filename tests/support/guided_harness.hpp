#pragma once
// The harness of the guide's tests: a base planner that records the goal it is given, a guided
// planner around it, a frame's request, and whether an option is refused.
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "saga/plan/guide/guided_planner.hpp"
#include "support/error_message.hpp"
#include "support/scenes.hpp"
#include "support/stub_planners.hpp"

namespace saga::plan::guide_test {

using mapping::OccupancyConfig;

// Records the goal it was asked for; one straight candidate towards it.
class GoalRecorder final : public Planner {
 public:
  PlanResult plan(const PlanRequest& r) override {
    if (delay_ms > 0) std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(delay_ms));
    goals.push_back(r.goal_body);
    PlanResult res;
    Candidate c;
    c.anchor = 3;
    c.trajectory = testing::straight(2.0 * r.goal_body.normalized());
    res.candidates.push_back(c);
    res.chosen = 0;
    return res;
  }
  std::string name() const override { return "recorder"; }
  std::vector<Vec3> goals;
  double delay_ms = 0.0;  // the time a plan takes
};

struct Guided {
  GoalRecorder* recorder;
  std::unique_ptr<GuidedPlanner> planner;
};

inline Guided guided(const GuideOptions& o = {}) {
  auto base = std::make_unique<GoalRecorder>();
  Guided g{base.get(), nullptr};
  g.planner = std::make_unique<GuidedPlanner>(std::move(base), o, OccupancyConfig{}, world::CameraConfig{}, MotionLimits{});
  return g;
}

inline PlanRequest request(const world::DepthImage& depth, const testing::Scene& scene, const Vec3& goal_world, double t) {
  PlanRequest r;
  r.depth = &depth;
  r.position_world = scene.pose.position;
  r.R_wb = Eigen::AngleAxisd(scene.pose.yaw_rad, Vec3::UnitZ()).toRotationMatrix();
  r.goal_body = r.R_wb.transpose() * (goal_world - scene.pose.position);
  r.time_s = t;
  return r;
}

// Whether the default options changed by `change` are refused with a message naming `key`.
inline bool refused(const std::function<void(GuideOptions&)>& change, const char* key) {
  GuideOptions o;
  change(o);
  return saga::testing::error_message([&] { o.validate(); }).find(key) != std::string::npos;
}

}  // namespace saga::plan::guide_test
