#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <set>

#include "saga/core/error.hpp"
#include "saga/core/random.hpp"

#include "saga/plan/manoeuvres.hpp"
#include "support/scenes.hpp"

namespace saga::plan {
namespace {

using testing::clear;
using testing::sampled_max;
using testing::Scene;
using testing::straight;

TEST(Brake, StraightStopMatchesTheClosedForm) {
  // From v0, decelerating at A from t = 0 to rest with zero acceleration: the speed is the cubic
  // v0 (1 - x s + (2x - 3) s^2 + (2 - x) s^3), s = t / T, x = A T / v0, whose deceleration stays
  // within A exactly when x >= 3/2; the stop lies v0 T / 2 - A T^2 / 12 ahead (0.5625 v0^2 / A at
  // the shortest T, against 0.5 for a constant deceleration). Near rest A is |v0| / 0.25 s.
  for (double v0 : {0.3, 2.0, 4.0})
    for (double a_max : {0.67, 2.67, 6.0}) {
      State s;
      s.velocity = Vec3(v0, 0, 0);
      s.acceleration = Vec3(0.5, 0.2, 0);  // replaced by the brake's own
      const Quintic q = brake_trajectory(s, a_max);
      const double A = std::min(a_max, v0 / 0.25);
      const double T_exact = 1.5 * v0 / A;
      EXPECT_GE(q.duration(), T_exact - 1e-9) << v0 << " " << a_max;
      EXPECT_LT(q.duration(), T_exact + 0.05 + 1e-9) << v0 << " " << a_max;
      const double T = q.duration();
      EXPECT_NEAR(q.position(T).x(), v0 * T / 2 - A * T * T / 12, 1e-9);
      EXPECT_NEAR(q.acceleration(0).x(), -A, 1e-9);
      EXPECT_NEAR(q.acceleration(0).y(), 0.0, 1e-12);
      for (int k = 0; k <= 100; ++k) EXPECT_GE(q.velocity(T * k / 100).x(), -1e-9);  // never backwards
    }
}

TEST(Brake, EndsAtRestWithinTheLimitAndNoGridDurationIsShorter) {
  Rng rng(5);
  for (int trial = 0; trial < 40; ++trial) {
    State s;
    s.velocity = testing::uniform3(rng, 0, 4, -1.5, 1.5, -0.5, 0.5);
    s.acceleration = testing::uniform3(rng, -2, 2, -2, 2, -0.5, 0.5);
    const double a_max = std::min(2.67, s.velocity.norm() / 0.25);  // A
    const Quintic q = brake_trajectory(s, 2.67);
    const State end = q.state(q.duration());
    EXPECT_LT(end.velocity.norm(), 1e-9);
    EXPECT_LT(end.acceleration.norm(), 1e-9);
    EXPECT_LT((q.state(0).velocity - s.velocity).norm(), 1e-12);
    EXPECT_LE(sampled_max(q, true), a_max * (1 + 1e-6)) << trial;
    // The same stop one grid step shorter breaks the limit.
    State from = q.state(0);
    const double T = q.duration() - 0.05;
    if (T > 1e-6) {
      State stop;
      stop.position = from.velocity * (T / 2) + from.acceleration * (T * T / 12);
      EXPECT_GT(sampled_max(Quintic(from, stop, T), true), a_max * (1 + 1e-6)) << trial;
    }
  }
  EXPECT_THROW(brake_trajectory(State{}, 0.0), Error);
  State bad;
  bad.velocity.x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(brake_trajectory(bad, 2.0), Error);
}

}  // namespace
}  // namespace saga::plan
