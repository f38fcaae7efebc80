// The yaw policy a vehicle and the simulator share: closed-form headings, brute force over random
// cases, and the controller's rate limit and look requests.
#include <gtest/gtest.h>

#include <cmath>

#include "saga/core/error.hpp"
#include "saga/core/random.hpp"
#include "saga/plan/flight/yaw_policy.hpp"

namespace saga::plan {
namespace {

TEST(YawPolicy, HeadingTargetsInClosedForm) {
  YawConfig c;
  ASSERT_EQ(c.policy, YawPolicy::kYopo);
  const auto deg = [](double d) { return d * kPi / 180.0; };
  // The goal straight ahead (dpsi = 0): the velocity's direction alone.
  EXPECT_NEAR(*yaw_heading_target(c, 0.0, Vec3(std::cos(deg(30)), std::sin(deg(30)), 0) * 3, Vec3(20, 0, 5)), deg(30), 1e-12);
  // The goal 90 deg to the left, flying straight: w = 3, heading atan2(3, 1).
  EXPECT_NEAR(*yaw_heading_target(c, 0.0, Vec3(2, 0, 0), Vec3(0, 7, 0)), std::atan2(3.0, 1.0), 1e-12);
  // Brute force over random cases: the heading of v_hat + 6 |dpsi| / pi g_hat.
  Rng rng(5);
  for (int k = 0; k < 200; ++k) {
    const double yaw = rng.uniform(-kPi, kPi);
    const Vec3 v(rng.normal(0, 2), rng.normal(0, 2), rng.normal(0, 1)), g(rng.normal(0, 10), rng.normal(0, 10), 0.0);
    const double dpsi = std::remainder(std::atan2(g.y(), g.x()) - yaw, 2 * kPi);
    Vec3 dir = 6.0 * std::abs(dpsi) / kPi * g.normalized();
    if (v.head<2>().norm() > 0.1) dir += Vec3(v.x(), v.y(), 0).normalized();
    EXPECT_NEAR(std::remainder(*yaw_heading_target(c, yaw, v, g) - std::atan2(dir.y(), dir.x()), 2 * kPi), 0.0, 1e-12);
  }
  // Hovering: towards the goal; hovering facing it: nothing to turn to.
  EXPECT_NEAR(*yaw_heading_target(c, 0.0, Vec3::Zero(), Vec3(5, 5, 0)), deg(45), 1e-12);
  EXPECT_FALSE(yaw_heading_target(c, 0.0, Vec3::Zero(), Vec3(5, 0, 0)).has_value());
  // The blend: (1 - w) v_hat + w g_hat.
  c.policy = YawPolicy::kBlend;
  c.goal_yaw_weight = 0.25;
  EXPECT_NEAR(*yaw_heading_target(c, 1.0, Vec3(0, 3, 0), Vec3(4, 0, 0)), std::atan2(0.75, 0.25), 1e-12);
}

TEST(YawPolicy, NamesParseAndTheConfigChecksItsRanges) {
  EXPECT_EQ(parse_yaw_policy("yopo"), YawPolicy::kYopo);
  EXPECT_EQ(parse_yaw_policy("blend"), YawPolicy::kBlend);
  EXPECT_STREQ(to_string(YawPolicy::kBlend), "blend");
  EXPECT_THROW(parse_yaw_policy("spin"), Error);
  YawConfig bad;
  bad.rate_limit_rps = 0;
  EXPECT_THROW(bad.validate(), Error);
  EXPECT_THROW(YawController(bad, 0.0), Error);
  EXPECT_THROW(YawController(YawConfig{}, std::nan("")), Error);
}

TEST(YawController, TurnsAtTheRateLimitAndHoldsALookUntilReached) {
  YawConfig c;
  const double dt = 0.02, step = c.rate_limit_rps * dt;
  // Facing the goal at rest: nothing to turn to.
  YawController still(c, 0.0);
  EXPECT_EQ(still.step(Vec3::Zero(), Vec3(10, 0, 0), dt), 0.0);
  // The goal behind on the left (yaw +179 deg): one rate-limited step per tick.
  YawController turning(c, 0.0);
  EXPECT_NEAR(turning.step(Vec3::Zero(), Vec3(-10, 0.1, 0), dt), step, 1e-15);
  EXPECT_NEAR(turning.step(Vec3::Zero(), Vec3(-10, 0.1, 0), dt), 2 * step, 1e-15);
  // A look 90 deg right, held until reached although the next plans ask for nothing.
  YawController looking(c, 0.0);
  looking.on_plan(-kPi / 2);
  const int ticks = static_cast<int>(std::ceil((kPi / 2) / step));
  for (int k = 0; k < ticks; ++k) {
    looking.on_plan(std::nan(""));
    looking.step(Vec3(2, 0, 0), Vec3(10, 0, 0), dt);
  }
  EXPECT_NEAR(looking.yaw(), -kPi / 2, 1e-12);
  looking.on_plan(std::nan(""));  // reached: handed back to the policy, which turns towards the goal
  EXPECT_GT(looking.step(Vec3(2, 0, 0), Vec3(10, 0, 0), dt), -kPi / 2);
  // Without look_until_reached the request is dropped by the next plan that asks nothing.
  c.look_until_reached = false;
  YawController dropping(c, 0.0);
  dropping.on_plan(-kPi / 2);
  dropping.step(Vec3::Zero(), Vec3(10, 0, 0), dt);
  EXPECT_NEAR(dropping.yaw(), -step, 1e-15);
  dropping.on_plan(std::nan(""));
  EXPECT_NEAR(dropping.step(Vec3::Zero(), Vec3(10, 0, 0), dt), 0.0, 1e-15);
}

}  // namespace
}  // namespace saga::plan
