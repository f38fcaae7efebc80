#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

#include "saga/core/error.hpp"
#include "saga/model/model_file.hpp"
#include "saga/plan/learned/learned_planner.hpp"
#include "saga/plan/stack/flight_planner.hpp"
#include "support/temp_dir.hpp"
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

// NaN out of the network was once a plain failed plan (an episode of them a timeout)
// and `saga plan` printed -nan; now it is a planner error, and model files with NaN weights or
// tensors of another shape are refused when loaded.
TEST(LearnedPlanner, NonFiniteOutputIsAPlannerErrorAndBadWeightsAreRefused) {
  model::PlannerNet bad = net(model::Arch::kSaga);
  {
    torch::NoGradGuard no_grad;
    bad->parameters().back().fill_(std::numeric_limits<float>::quiet_NaN());
  }
  LearnedPlanner planner(bad);
  const world::DepthImage d = depth_from_start();
  PlanRequest r;
  r.depth = &d;
  r.goal_body = Vec3(10, 0, 0);
  const PlanResult res = planner.plan(r);
  EXPECT_EQ(res.status, PlanStatus::kPlannerError);
  EXPECT_EQ(res.chosen, -1);
  EXPECT_NE(res.error.find("not finite"), std::string::npos);
  EXPECT_EQ(to_string(res.status), "planner_error");

  const std::string dir = saga::testing::temp_dir("bad_weights");
  model::save_model(bad, dir + "/nan.pt");
  const auto message = [](const std::string& path) {
    try {
      model::load_model(path);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("<no error>");
  };
  EXPECT_NE(message(dir + "/nan.pt").find("holds NaN or inf"), std::string::npos);
  model::PlannerNet reshaped = net(model::Arch::kSaga);
  {
    torch::NoGradGuard no_grad;
    reshaped->parameters().back().set_(torch::zeros({3}));
  }
  model::save_model(reshaped, dir + "/shape.pt");
  EXPECT_NE(message(dir + "/shape.pt").find("the architecture needs"), std::string::npos);
  // Found by fuzz_model_file: LibTorch 1.13's TorchScript parser segfaults on some corrupted
  // archives. Every stored entry's CRC-32 is now checked first, so a flipped byte is named.
  model::save_model(reshaped = net(model::Arch::kSaga), dir + "/flipped.pt");
  std::string bytes;
  {
    std::ifstream in(dir + "/flipped.pt", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  for (size_t at : {bytes.size() / 3, size_t{200}}) {  // weights, then the first entries (code)
    std::string flipped = bytes;
    flipped[at] = static_cast<char>(flipped[at] ^ 0x20);
    std::ofstream(dir + "/flipped.pt", std::ios::binary | std::ios::trunc) << flipped;
    EXPECT_NE(message(dir + "/flipped.pt").find("is damaged"), std::string::npos) << message(dir + "/flipped.pt");
  }
}

// A file named after an architecture must hold it: the benchmark labels flights by the name.
TEST(FlightPlanner, AModelFileNamedAfterAnotherArchitectureIsRefused) {
  const std::string dir = saga::testing::temp_dir("arch_names");
  model::PlannerNet saga_net = net(model::Arch::kSaga);
  model::save_model(saga_net, dir + "/yopo.pt");
  FlightStackConfig c;
  c.models_dir = dir;
  try {
    make_flight_planner("yopo", c, 2.0);
    ADD_FAILURE() << "a saga network flown as yopo";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("holds a saga network, not yopo"), std::string::npos) << e.what();
  }
  model::save_model(saga_net, dir + "/my-saga.pt");  // another name is its own label
  EXPECT_NO_THROW(make_flight_planner("my-saga", c, 2.0));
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

TEST(FlightPlanner, BuildsEveryNameTheBenchmarkTakes) {
  const std::string dir = saga::testing::temp_dir("flight_planner");
  model::PlannerNet saga_net = net(model::Arch::kSaga);
  model::save_model(saga_net, dir + "/saga.pt");
  FlightStackConfig stack = read_flight_stack_config(Config(), dir);
  stack.arrival.enabled = false;
  EXPECT_EQ(make_flight_planner("saga", stack, 3.0)->name(), "saga");
  EXPECT_EQ(make_flight_planner("saga+check", stack, 3.0)->name(), "saga+check");
  EXPECT_EQ(make_flight_planner("saga+oracle+check", stack, 3.0)->name(), "saga+oracle+check");
  EXPECT_EQ(make_flight_planner("expert", stack, 3.0)->name(), "expert");
  EXPECT_EQ(make_flight_planner(dir + "/saga.pt", stack, 3.0)->name(), "saga");
  // A model name with no file is not known: the names that are, the nearest among them; a
  // missing model file names the command that makes one.
  try {
    make_flight_planner("yopo", stack, 3.0);
    ADD_FAILURE() << "a missing model was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'yopo' is not known"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("fast-planner, onnx:FILE, saga."), std::string::npos) << e.what();
  }
  try {
    make_flight_planner(dir + "/none.pt", stack, 3.0);
    ADD_FAILURE() << "a missing model file was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("saga train"), std::string::npos) << e.what();
  }
  // The network planned through the stack equals the network alone (the check off, no arrival).
  const world::DepthImage d = depth_from_start();
  PlanRequest r;
  r.depth = &d;
  r.velocity_body = Vec3(2, 0, 0);
  r.goal_body = Vec3(30, 5, 0);
  LearnedPlannerOptions o;
  o.speed_mps = 3.0;
  const PlanResult alone = LearnedPlanner::from_file(dir + "/saga.pt", o)->plan(r);
  const PlanResult stacked = make_flight_planner("saga", stack, 3.0)->plan(r);
  EXPECT_EQ(stacked.chosen, alone.chosen);
  EXPECT_EQ(stacked.best().trajectory.quintic().coeffs(), alone.best().trajectory.quintic().coeffs());
}

}  // namespace
}  // namespace saga::plan
