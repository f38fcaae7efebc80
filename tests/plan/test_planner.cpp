#include <gtest/gtest.h>

#include <filesystem>

#include "saga/core/error.hpp"
#include "saga/model/model_file.hpp"
#include "saga/plan/learned_planner.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"

namespace saga::plan {
namespace {

world::DepthImage depth_from_start() {
  const world::GeometricWorld w(world::generate_pillars({}, 7));
  Pose p;
  p.position = w.spec().start;
  return world::DepthCamera().render(w, p);
}

model::PlannerNet net(model::Arch arch) {
  model::ModelConfig c;
  c.arch = arch;
  c.seed = 2;
  return model::make_network(c);
}

TEST(LearnedPlanner, ReturnsEveryCandidateAndTheLowestScore) {
  for (model::Arch arch : {model::Arch::kSaga, model::Arch::kSagaNoPpe, model::Arch::kYopo}) {
    LearnedPlanner planner(net(arch));
    const world::DepthImage d = depth_from_start();
    PlanRequest r;
    r.depth = &d;
    r.velocity_body = Vec3(2, 0.1, 0);
    r.accel_body = Vec3(0.5, 0, 0.2);
    r.goal_body = Vec3(30, 5, 0);
    const PlanResult res = planner.plan(r);
    ASSERT_EQ(res.status, PlanStatus::kOk);
    ASSERT_EQ(res.candidates.size(), 15u);
    for (const auto& c : res.candidates) {
      EXPECT_LE(res.best().score, c.score);
      EXPECT_LT(c.trajectory.position(0).norm(), 1e-12);
      EXPECT_LT((c.trajectory.velocity(0) - r.velocity_body).norm(), 1e-9);
      EXPECT_LT((c.trajectory.position(planner.horizon()) - c.terminal_body.position).norm(), 1e-9);
    }
    EXPECT_GT(res.latency_ms, 0.0);
    EXPECT_EQ(planner.name(), model::to_string(arch));
  }
}

TEST(LearnedPlanner, SpeedChangeScalesLimitsAndHorizon) {
  const LearnedPlanner train_speed(net(model::Arch::kSaga));
  LearnedPlannerOptions o;
  o.speed_mps = 3.0;
  const LearnedPlanner slow(net(model::Arch::kSaga), o);
  EXPECT_NEAR(slow.limits().max_speed_mps, 3.0, 1e-12);
  EXPECT_NEAR(slow.limits().max_accel_mps2, 1.5, 1e-12);
  EXPECT_NEAR(slow.horizon(), 2.0 * train_speed.horizon(), 1e-12);
}

TEST(LearnedPlanner, BadInputIsAClearError) {
  LearnedPlanner planner(net(model::Arch::kSaga));
  world::DepthImage d = depth_from_start();
  PlanRequest r;
  r.depth = &d;
  r.goal_body = Vec3(10, 0, 0);
  auto message = [&](const PlanRequest& q) {
    try {
      planner.plan(q);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("<no error>");
  };
  EXPECT_EQ(message(r), "<no error>");
  world::DepthImage small = d;
  small.width = 80;
  PlanRequest q = r;
  q.depth = &small;
  EXPECT_NE(message(q).find("160x96"), std::string::npos);
  world::DepthImage nan = d;
  nan.depth[100] = std::nanf("");
  q = r;
  q.depth = &nan;
  EXPECT_NE(message(q).find("depth pixel"), std::string::npos);
  q = r;
  q.goal_body = Vec3::Zero();
  EXPECT_NE(message(q).find("goal is at the vehicle"), std::string::npos);
  q = r;
  q.velocity_body.x() = std::numeric_limits<double>::infinity();
  EXPECT_NE(message(q).find("finite"), std::string::npos);
  q = r;
  q.depth = nullptr;
  EXPECT_NE(message(q).find("no depth"), std::string::npos);
  EXPECT_THROW(LearnedPlanner::from_file("/nonexistent/model.pt"), Error);
}

}  // namespace
}  // namespace saga::plan
