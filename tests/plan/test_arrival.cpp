#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/core/random.hpp"
#include "saga/plan/safety/arrival_planner.hpp"
#include "saga/world/geometric_world.hpp"
#include "support/error_message.hpp"
#include "support/scenes.hpp"
#include "support/stub_planners.hpp"

namespace saga::plan {
namespace {

using testing::sampled_max;
using testing::Scene;
using testing::clear;

TEST(ArrivalTrajectory, FromRestMatchesTheClosedFormMinimumJerkDuration) {
  // Rest to rest over D in T: peak speed 15 D / (8 T), peak acceleration 10 D / (sqrt(3) T^2).
  const ArrivalOptions o;
  for (double D : {0.8, 2.0, 5.0, 7.4})
    for (const MotionLimits& lim : {MotionLimits{2.0, 0.67}, MotionLimits{4.0, 2.67}, MotionLimits{6.0, 6.0}}) {
      const double T_exact = std::max(15.0 * D / (8.0 * lim.max_speed_mps),
                                      std::sqrt(10.0 * D / (std::sqrt(3.0) * lim.max_accel_mps2)));
      const auto q = arrival_trajectory(State{}, Vec3(D, 0, 0), lim, o.search());
      ASSERT_TRUE(q.has_value());
      EXPECT_GE(q->duration(), T_exact - 1e-9) << D;
      EXPECT_LT(q->duration(), T_exact + o.duration_step_s + 1e-9) << D;
    }
}

TEST(ArrivalTrajectory, EndsAtTheGoalAtRestWithinLimitsAndNoGridDurationIsShorter) {
  Rng rng(11);
  const ArrivalOptions o;
  const MotionLimits lim{4.0, 6.0 * (4.0 / 6.0) * (4.0 / 6.0)};
  for (int trial = 0; trial < 40; ++trial) {
    State s;
    s.velocity = testing::uniform3(rng, 0, 4, -1.5, 1.5, -0.5, 0.5);
    if (s.velocity.norm() > 4.0) s.velocity *= 3.9 / s.velocity.norm();
    s.acceleration = testing::uniform3(rng, -1, 1, -1, 1, -0.5, 0.5);
    const Vec3 goal = testing::uniform3(rng, -2, 7, -4, 4, -0.5, 0.5);
    const auto q = arrival_trajectory(s, goal, lim, o.search());
    ASSERT_TRUE(q.has_value()) << trial;
    const State end = q->state(q->duration());
    EXPECT_LT((end.position - goal).norm(), 1e-9);
    EXPECT_LT(end.velocity.norm(), 1e-9);
    EXPECT_LT(end.acceleration.norm(), 1e-9);
    EXPECT_LE(sampled_max(*q, false), lim.max_speed_mps + 1e-9);
    EXPECT_LE(sampled_max(*q, true), lim.max_accel_mps2 + 1e-9);
    // Every shorter duration on the grid breaks a limit.
    for (double T = q->duration() - o.duration_step_s; T > 1e-6; T -= o.duration_step_s) {
      const Quintic shorter(s, State{goal, Vec3::Zero(), Vec3::Zero()}, T);
      EXPECT_TRUE(sampled_max(shorter, false) > lim.max_speed_mps * (1 - 1e-3) ||
                  sampled_max(shorter, true) > lim.max_accel_mps2 * (1 - 1e-3))
          << trial << " T " << T;
    }
  }
}

Quintic straight_to(const Vec3& goal_body, double speed = 3.0) {
  State s;
  s.velocity = speed * goal_body.normalized();
  return *arrival_trajectory(s, goal_body, MotionLimits{4.0, 2.67});
}

TEST(PathClearInDepth, ClosedFormCases) {
  Scene open;
  EXPECT_TRUE(clear(check_path_in_depth(straight_to(Vec3(6, 0, 0)), open.depth(), open.camera, 0.5, 1.0)));
  EXPECT_TRUE(clear(check_path_in_depth(straight_to(Vec3(6, 2, 0)), open.depth(), open.camera, 0.5, 1.0)));
  // The ground, 1.5 m below: a path down to 0.8 m keeps 0.5 m of it (it is not clear at 0.3 m).
  EXPECT_TRUE(clear(check_path_in_depth(straight_to(Vec3(6, 0, -0.7)), open.depth(), open.camera, 0.5, 1.0)));
  EXPECT_FALSE(clear(check_path_in_depth(straight_to(Vec3(6, 0, -1.2)), open.depth(), open.camera, 0.5, 1.0)));
  // Out of view: to the side (the camera sees +-45 deg) or behind.
  EXPECT_FALSE(clear(check_path_in_depth(straight_to(Vec3(1, 5, 0)), open.depth(), open.camera, 0.5, 1.0)));
  EXPECT_FALSE(clear(check_path_in_depth(straight_to(Vec3(-5, 0, 0), 0.0), open.depth(), open.camera, 0.5, 1.0)));
  // A pillar on the straight line; beside it with 0.35 m and with 0.75 m of surface clearance.
  for (double gap : {-1.0, 0.35, 0.75}) {
    Scene s;
    const double r = 0.3;
    s.pillar(4.0, gap < 0 ? 0.0 : gap + r, r);
    EXPECT_EQ(clear(check_path_in_depth(straight_to(Vec3(6, 0, 0)), s.depth(), s.camera, 0.5, 1.0)), gap > 0.5) << gap;
  }
  // A goal hidden behind a wide pillar: the space there is unseen.
  Scene wall;
  wall.pillar(7.0, 0.0, 1.0);
  EXPECT_FALSE(clear(check_path_in_depth(straight_to(Vec3(8.5, 0, 0)), wall.depth(), wall.camera, 0.5, 1.0)));
  // A pillar beside the vehicle, out of view, more than the clearance from the path.
  Scene beside;
  beside.pillar(0.0, 1.0, 0.3);
  EXPECT_TRUE(clear(check_path_in_depth(straight_to(Vec3(6, 0, 0)), beside.depth(), beside.camera, 0.5, 1.0)));
  // A wrong image is an error that names both sizes.
  world::DepthImage small;
  small.width = 80;
  small.height = 48;
  small.depth.assign(80 * 48, world::DepthImage::kNoHit);
  try {
    clear(check_path_in_depth(straight_to(Vec3(6, 0, 0)), small, open.camera, 0.5, 1.0));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("80x48"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("160x96"), std::string::npos) << e.what();
  }
}

TEST(PathClearInDepth, AClearPathKeepsItsClearanceOnTheTrueMapOverSeededScenes) {
  // Brute force: whatever the check passes keeps the clearance on the exact map, up to what one
  // frame cannot see (the far sides of pillars, surfaces between pixel centres).
  Rng rng(5);
  const double clearance = 0.5;
  int passed = 0;
  double worst = std::numeric_limits<double>::infinity();
  for (int trial = 0; trial < 400; ++trial) {
    Scene s;
    s.pose.yaw_rad = rng.uniform(-0.3, 0.3);
    s.pose.pitch_rad = rng.uniform(-0.1, 0.1);
    s.pose.roll_rad = rng.uniform(-0.1, 0.1);
    for (int k = 0; k < 10; ++k) s.random_pillar(rng, 1.5, 10, -5, 5, 0.12, 0.5);
    const world::GeometricWorld w(s.spec);
    if (w.distance(s.pose.position) < 0.6) continue;
    State st;
    st.velocity = testing::uniform3(rng, 0.5, 4, -1, 1, -0.3, 0.3);
    const Vec3 goal = testing::uniform3(rng, 2, 7.5, -3, 3, -0.4, 0.4);
    const auto q = arrival_trajectory(st, goal, MotionLimits{4.0, 2.67});
    ASSERT_TRUE(q.has_value());
    if (!clear(check_path_in_depth(*q, s.depth(), s.camera, clearance, 1.0))) continue;
    ++passed;
    const Mat3 R = world_from_body(s.pose);
    for (int k = 0; k <= 200; ++k) {
      const Vec3 p = q->position(q->duration() * k / 200);
      if (p.norm() <= 1.0) continue;
      worst = std::min(worst, w.distance(s.pose.position + R * p));
    }
  }
  EXPECT_GT(passed, 100);  // the test says something
  // Measured: 175 of these scenes pass, the worst comes 0.498 m close (the pixel grid); the bound
  // leaves room for other libm's, and stays well clear of the 0.25 m collision distance.
  EXPECT_GT(worst, clearance - 0.1) << passed << " paths passed";
}

TEST(ArrivalPlanner, StopsAtAVisibleGoalWithinItsRadiusAndLeavesEverythingElseToTheBase) {
  Scene open, hidden;
  hidden.pillar(4.0, 0.0, 0.5);
  const world::DepthImage d_open = open.depth(), d_hidden = hidden.depth();
  ArrivalOptions o;
  ArrivalPlanner p(std::make_unique<testing::FixedPlanner>(), o, MotionLimits{4.0, 2.67}, open.camera);
  EXPECT_EQ(p.name(), "fixed");
  PlanRequest r;
  r.depth = &d_open;
  r.velocity_body = Vec3(3, 0, 0);
  r.goal_body = Vec3(6, 0.5, 0);
  PlanResult res = p.plan(r);
  ASSERT_EQ(res.status, PlanStatus::kOk);
  EXPECT_EQ(res.best().source, PlanSource::kArrival);
  EXPECT_LT((res.best().trajectory.position(res.best().trajectory.duration()) - r.goal_body).norm(), 1e-9);
  EXPECT_LT(res.best().trajectory.velocity(0).x() - 3.0, 1e-12);
  EXPECT_GE(res.latency_ms, 0.0);
  r.goal_body = Vec3(o.radius_m + 0.1, 0, 0);  // beyond the radius
  EXPECT_EQ(p.plan(r).best().anchor, 7);
  r.goal_body = Vec3(6, 0, 0);
  r.depth = &d_hidden;  // the way is blocked
  EXPECT_EQ(p.plan(r).best().anchor, 7);
  o.enabled = false;
  ArrivalPlanner off(std::make_unique<testing::FixedPlanner>(), o, MotionLimits{4.0, 2.67}, open.camera);
  r.depth = &d_open;
  EXPECT_EQ(off.plan(r).best().anchor, 7);
  // A bad state is not the arrival's to judge: the base reports it.
  r.velocity_body.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(p.plan(r), Error);
}

TEST(ArrivalOptions, ConfigReaderChecksItsFields) {
  EXPECT_EQ(read_arrival_options(Config()).radius_m, ArrivalOptions{}.radius_m);
  const Config c = Config::from_string("arrival: {radius_m: 4, enabled: false}", "t.yaml");
  EXPECT_EQ(read_arrival_options(c).radius_m, 4.0);
  EXPECT_FALSE(read_arrival_options(c).enabled);
  const auto message = [](const std::string& yaml) {
    return saga::testing::error_message([&] { read_arrival_options(Config::from_string(yaml, "t.yaml")); });
  };
  EXPECT_NE(message("arrival: {radius_m: -1}").find("arrival.radius_m"), std::string::npos);
  EXPECT_NE(message("arrival: {clearance: 1}").find("unknown key 'clearance'"), std::string::npos);
  EXPECT_NE(message("arrival: {max_duration_s: .nan}").find("max_duration_s"), std::string::npos);
  // A step of 1e-9 s made the duration search 2e10 tries long (a hang), once.
  EXPECT_NE(message("arrival: {duration_step_s: 1e-9}").find("arrival.duration_step_s: 1e-09 is out of range [0.001, 1]"),
            std::string::npos);
  EXPECT_NE(message("arrival: {max_duration_s: 1e9}").find("out of range [duration_step_s, 600]"), std::string::npos);
}

}  // namespace
}  // namespace saga::plan
