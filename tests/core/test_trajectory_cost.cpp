#include <gtest/gtest.h>

#include <cmath>

#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/core/random.hpp"
#include "saga/core/trajectory_cost.hpp"
#include "support/error_message.hpp"

namespace saga {
namespace {

TEST(TrajectoryCost, ConstantVelocityLineAtConstantDistanceIsClosedForm) {
  // p(t) = v t along x: no jerk, no acceleration; every sample 2 m from the obstacle.
  const double T = 5.0 / 3.0, speed = 6.0;
  State start, end;
  start.velocity = Vec3(speed, 0, 0);
  end.position = Vec3(speed * T, 0, 0);
  end.velocity = start.velocity;
  const Quintic q(start, end, T);
  CostWeights w;
  w.ceiling_m = 0.0;  // the paper's objective: no virtual ceiling
  const auto c = trajectory_cost(q, Vec3(20, 0, 0), Mat3::Identity(), Vec3(1, 2, 3), w, [](const Vec3&) { return 2.0; });
  EXPECT_NEAR(c.smoothness, 0.0, 1e-9);
  EXPECT_NEAR(c.acceleration, 0.0, 1e-9);
  EXPECT_NEAR(c.safety, std::exp(-(2.0 - w.safety_d0_m) / w.safety_sigma_m), 1e-12);
  EXPECT_NEAR(c.goal, 20.0 - speed * T - 0.5, 1e-9);  // SmoothL1 in its linear part
  EXPECT_NEAR(c.total, w.safety * c.safety + w.goal * c.goal, 1e-9);
}

TEST(TrajectoryCost, RestToRestMinimumJerkAndWorldSamples) {
  // Rest to rest over L in T: the quintic is the minimum-jerk profile, int jerk^2 = 720 L^2 / T^5
  // and int acc^2 = 120 L^2 / (7 T^3). The goal 0.5 m beyond the end: SmoothL1 quadratic part.
  Rng rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const double L = rng.uniform(1.0, 10.0), T = rng.uniform(0.5, 4.0);
    const Vec3 dir = Vec3(rng.normal(0, 1), rng.normal(0, 1), rng.normal(0, 1)).normalized();
    State end;
    end.position = L * dir;
    const Quintic q(State{}, end, T);
    Pose pose;
    pose.position = Vec3(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(1, 3));
    pose.yaw_rad = rng.uniform(-3, 3);
    pose.pitch_rad = rng.uniform(-0.3, 0.3);
    const Mat3 R = world_from_body(pose);
    CostWeights w;
    w.safety_samples = 7;
    w.ceiling_m = 0.0;
    // Distance = world height: the samples go through R and the position.
    const auto c = trajectory_cost(q, (L + 0.5) * dir, R, pose.position, w, [](const Vec3& p) { return p.z(); });
    double safety = 0;
    for (int k = 1; k <= 7; ++k) safety += std::exp(-((R * q.position(T * k / 7.0) + pose.position).z() - w.safety_d0_m) / w.safety_sigma_m);
    EXPECT_NEAR(c.smoothness, 720.0 * L * L / std::pow(T, 5), 1e-8 * (1 + c.smoothness));
    EXPECT_NEAR(c.acceleration, 120.0 * L * L / (7.0 * std::pow(T, 3)), 1e-8 * (1 + c.acceleration));
    EXPECT_NEAR(c.safety, safety / 7.0, 1e-12);
    EXPECT_NEAR(c.goal, 0.5 * 0.25, 1e-9);
    // J is its distance-free part plus the weighted safety term.
    const auto height = [](const Vec3& p) { return p.z(); };
    EXPECT_NEAR(motion_cost(q, (L + 0.5) * dir, w).total + w.safety * safety_cost(q, R, pose.position, w, height), c.total,
                1e-12 * (1 + c.total));
  }
}

TEST(TrajectoryCost, LateralGoalTermIsTheEndsDistanceFromTheGoalLine) {
  // The end at L along a direction theta off the goal line: along-track L cos(theta), off-track
  // L sin(theta); the lateral term is the latter as it is (YOPO's plain norm), w_l of it under w_g.
  Rng rng(11);
  for (int trial = 0; trial < 40; ++trial) {
    const double L = rng.uniform(1.0, 12.0), theta = rng.uniform(-1.2, 1.2), G = rng.uniform(2.0, 80.0);
    const Vec3 g_hat = Vec3(rng.normal(0, 1), rng.normal(0, 1), rng.normal(0, 1)).normalized();
    const Vec3 side = g_hat.cross(Vec3(rng.normal(0, 1), rng.normal(0, 1), rng.normal(0, 1))).normalized();
    State end;
    end.position = L * (std::cos(theta) * g_hat + std::sin(theta) * side);
    const Quintic q(State{}, end, 2.0);
    CostWeights w;
    w.goal_lateral = rng.uniform(0.01, 1.0);
    w.goal = rng.uniform(0.05, 1.0);
    const auto c = motion_cost(q, G * g_hat, w);
    const double off = L * std::abs(std::sin(theta)), along = G - L * std::cos(theta);
    const double expect_goal = std::abs(along) < 1.0 ? 0.5 * along * along : std::abs(along) - 0.5;
    EXPECT_NEAR(c.goal_lateral, off, 1e-9);
    EXPECT_NEAR(c.goal, expect_goal, 1e-9);
    CostWeights none = w;
    none.goal_lateral = 0.0;
    EXPECT_NEAR(c.total - w.goal * w.goal_lateral * off, motion_cost(q, G * g_hat, none).total, 1e-9);
  }
  // The default is YOPO's: an end 10 m out and 20 deg off a goal 10 m away costs
  // w_g (SmoothL1(10 - 10 cos 20) + 0.5 * 10 sin 20) = 0.28 in goal terms, 0.027 without the lateral part.
  EXPECT_EQ(CostWeights{}.goal_lateral, 0.5);
  EXPECT_EQ(CostWeights{}.goal, 0.15);
  State end;
  const double th = 20.0 * kPi / 180.0;
  end.position = Vec3(10 * std::cos(th), 10 * std::sin(th), 0);
  const Quintic q(State{}, end, 2.0);
  CostWeights only_goal;
  only_goal.smoothness = only_goal.acceleration = 0.0;
  EXPECT_NEAR(motion_cost(q, Vec3(10, 0, 0), only_goal).total, 0.2837, 1e-3);
  only_goal.goal_lateral = 0.0;
  EXPECT_NEAR(motion_cost(q, Vec3(10, 0, 0), only_goal).total, 0.0272, 1e-3);
  // A negative or non-finite weight is refused by name.
  for (const char* bad : {"cost: {goal_lateral: -0.1}", "cost: {goal_lateral: .nan}", "cost: {goal_lateral: .inf}"}) {
    const std::string message = saga::testing::error_message([&] { read_cost_weights(Config::from_string(bad, "t.yaml")); });
    EXPECT_NE(message.find("cost.goal_lateral"), std::string::npos) << message;
  }
}

TEST(TrajectoryCost, BarrierChargesTheClosestSampleOnly) {
  // Constant velocity along x past a wall at y = 0.5 + 0.05 x: the samples' distances fall
  // linearly, so the closest one is the last (x = 6, d = 0.2), and the barrier is closed form.
  State start, end;
  start.velocity = end.velocity = Vec3(-3, 0, 0);
  end.position = Vec3(-6, 0, 0);
  const Quintic q(start, end, 2.0);
  const auto wall = [](const Vec3& p) { return 0.5 + 0.05 * p.x(); };  // 0.5 at x = 0, 0.2 at x = -6
  CostWeights w;
  w.ceiling_m = 0.0;
  const auto off = trajectory_cost(q, Vec3(-10, 0, 0), Mat3::Identity(), Vec3::Zero(), w, wall);
  EXPECT_NEAR(off.barrier, std::pow((0.6 - 0.2) / 0.6, 2), 1e-12);
  w.barrier = 10.0;
  const auto on = trajectory_cost(q, Vec3(-10, 0, 0), Mat3::Identity(), Vec3::Zero(), w, wall);
  EXPECT_NEAR(on.total - off.total, 10.0 * std::pow(0.4 / 0.6, 2), 1e-12);
  EXPECT_NEAR(on.safety, off.safety, 0.0);
  // Farther than d_b everywhere: nothing charged.
  const auto clear = trajectory_cost(q, Vec3(-10, 0, 0), Mat3::Identity(), Vec3::Zero(), w, [](const Vec3&) { return 0.61; });
  EXPECT_EQ(clear.barrier, 0.0);
  // The obstacle terms of one pass are what trajectory_cost adds to the motion terms.
  EXPECT_NEAR(motion_cost(q, Vec3(-10, 0, 0), w).total + obstacle_terms(q, Mat3::Identity(), Vec3::Zero(), w, wall).weighted(w),
              on.total, 1e-12);
  const auto bad = [](const std::string& yaml) {
    return saga::testing::error_message([&] { read_cost_weights(Config::from_string(yaml, "t.yaml")); });
  };
  EXPECT_NE(bad("cost: {barrier: -1}").find("cost.barrier"), std::string::npos);
  EXPECT_NE(bad("cost: {barrier_m: 0}").find("cost.barrier_m"), std::string::npos);
}

TEST(TrajectoryCost, VirtualCeilingIsTheNearerObstacleAboveIt) {
  // Level flight at z = 3 with obstacles 10 m away: a ceiling at 4 m makes every sample 1 m clear.
  State start, end;
  start.velocity = end.velocity = Vec3(3, 0, 0);
  end.position = Vec3(6, 0, 0);
  const Quintic q(start, end, 2.0);
  CostWeights w;
  EXPECT_EQ(w.ceiling_m, 0.0);  // the default: none, as YOPO (its ESDF reaches above the map)
  w.ceiling_m = 0.0;
  const auto far = [](const Vec3&) { return 10.0; };
  const double open = trajectory_cost(q, Vec3(10, 0, 0), Mat3::Identity(), Vec3(0, 0, 3), w, far).safety;
  w.ceiling_m = 4.0;
  const double capped = trajectory_cost(q, Vec3(10, 0, 0), Mat3::Identity(), Vec3(0, 0, 3), w, far).safety;
  EXPECT_NEAR(open, std::exp(-(10.0 - w.safety_d0_m) / w.safety_sigma_m), 1e-12);
  EXPECT_NEAR(capped, std::exp(-(1.0 - w.safety_d0_m) / w.safety_sigma_m), 1e-12);
}

TEST(TrajectoryCost, GoalAtTheVehicleIsAnError) {
  const Quintic q(State{}, State{}, 1.0);
  EXPECT_THROW(trajectory_cost(q, Vec3::Zero(), Mat3::Identity(), Vec3::Zero(), CostWeights{}, [](const Vec3&) { return 1.0; }),
               Error);
}

}  // namespace
}  // namespace saga
