#include <gtest/gtest.h>

#include <cmath>

#include "saga/core/bspline.hpp"
#include "saga/core/error.hpp"
#include "saga/core/random.hpp"
#include "saga/core/trajectory.hpp"

namespace saga {
namespace {

std::vector<Vec3> random_points(Rng& rng, int n) {
  std::vector<Vec3> q;
  for (int i = 0; i < n; ++i) q.emplace_back(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(0, 2));
  return q;
}

TEST(UniformBspline, KnotValuesAndAStraightLineInClosedForm) {
  Rng rng(1);
  const std::vector<Vec3> q = random_points(rng, 9);
  const UniformBspline b(q, 0.4);
  EXPECT_DOUBLE_EQ(b.duration(), 6 * 0.4);
  for (int i = 0; i + 2 < 9; ++i) {
    const double t = 0.4 * i;
    const size_t k = static_cast<size_t>(i);
    EXPECT_LT((b.position(t) - (q[k] + 4 * q[k + 1] + q[k + 2]) / 6).norm(), 1e-12) << i;
    EXPECT_LT((b.velocity(t) - (q[k + 2] - q[k]) / (2 * 0.4)).norm(), 1e-12) << i;
    EXPECT_LT((b.acceleration(t) - (q[k] - 2 * q[k + 1] + q[k + 2]) / (0.4 * 0.4)).norm(), 1e-9) << i;
  }
  // Equally spaced collinear control points: constant velocity, zero acceleration.
  std::vector<Vec3> line;
  for (int i = 0; i < 6; ++i) line.push_back(Vec3(0.5 * i, 1, 2));
  const UniformBspline l(line, 0.25);
  for (double t = 0; t <= l.duration(); t += 0.07) {
    EXPECT_LT((l.velocity(t) - Vec3(2, 0, 0)).norm(), 1e-12);
    EXPECT_LT(l.acceleration(t).norm(), 1e-9);
  }
  EXPECT_DOUBLE_EQ(l.max_axis_velocity(), 2.0);
}

TEST(UniformBspline, DerivativesMatchFiniteDifferencesAndAreContinuousAtKnots) {
  Rng rng(2);
  const UniformBspline b(random_points(rng, 12), 0.3);
  for (int k = 0; k < 200; ++k) {
    const double t = rng.uniform(1e-3, b.duration() - 1e-3), h = 1e-6;
    for (int order = 0; order < 3; ++order) {
      const Vec3 fd = (b.derivative(t + h, order) - b.derivative(t - h, order)) / (2 * h);
      const Vec3 d = b.derivative(t, order + 1);
      // The jerk jumps at knots; away from them it is the derivative of the acceleration.
      if (order < 2 || std::abs(std::remainder(t / 0.3, 1.0)) > 1e-4)
        EXPECT_LT((fd - d).norm(), 1e-4 * (1 + d.norm())) << t << " order " << order;
    }
  }
  for (int i = 1; i < 9; ++i)
    for (int order = 0; order < 3; ++order)
      EXPECT_LT((b.derivative(0.3 * i - 1e-9, order) - b.derivative(0.3 * i + 1e-9, order)).norm(), 1e-5);
  // The convex hull bounds every axis.
  for (double t = 0; t <= b.duration(); t += 0.01) {
    EXPECT_LE(b.velocity(t).cwiseAbs().maxCoeff(), b.max_axis_velocity() + 1e-9);
    EXPECT_LE(b.acceleration(t).cwiseAbs().maxCoeff(), b.max_axis_acceleration() + 1e-9);
  }
}

TEST(UniformBspline, FitsACubicExactlyAndAQuinticClosely) {
  // A cubic is a B-spline: the fit through its samples and its end derivatives is exact.
  const auto p = [](double t) { return Vec3(1 + 2 * t - t * t + 0.3 * t * t * t, -t + 0.5 * t * t, 0.2 * t * t * t); };
  const auto v = [](double t) { return Vec3(2 - 2 * t + 0.9 * t * t, -1 + t, 0.6 * t * t); };
  const auto a = [](double t) { return Vec3(-2 + 1.8 * t, 1.0, 1.2 * t); };
  std::vector<Vec3> pts;
  for (int i = 0; i <= 10; ++i) pts.push_back(p(0.2 * i));
  const UniformBspline f = UniformBspline::fit(pts, 0.2, v(0), v(2), a(0), a(2));
  for (double t = 0; t <= 2.0; t += 0.05) {
    EXPECT_LT((f.position(t) - p(t)).norm(), 1e-9) << t;
    EXPECT_LT((f.velocity(t) - v(t)).norm(), 1e-8) << t;
  }
  // A quintic, spans of 0.1 s: within a millimetre, the end states kept.
  State s, e;
  s.velocity = Vec3(2, 0, 0);
  s.acceleration = Vec3(0, 1, 0);
  e.position = Vec3(8, 3, 1);
  e.velocity = Vec3(3, 1, 0);
  const Quintic q(s, e, 3.0);
  const UniformBspline b = UniformBspline::from_quintic(q, 0.1);
  EXPECT_NEAR(b.duration(), 3.0, 1e-12);
  for (double t = 0; t <= 3.0; t += 0.01) EXPECT_LT((b.position(t) - q.position(t)).norm(), 1e-3) << t;
  EXPECT_LT((b.velocity(0) - s.velocity).norm(), 1e-6);
  EXPECT_LT((b.velocity(3.0) - e.velocity).norm(), 1e-6);
  EXPECT_LT((b.acceleration(0) - s.acceleration).norm(), 1e-2);
}

TEST(UniformBspline, StretchedFliesThePathSlowerFromTheGivenStartState) {
  // A cubic is fitted exactly: the stretched curve is the same cubic at ratio times the time.
  const auto p = [](double t) { return Vec3(1 + 2 * t - t * t + 0.3 * t * t * t, -t + 0.5 * t * t, 0.2 * t * t * t); };
  const auto v = [](double t) { return Vec3(2 - 2 * t + 0.9 * t * t, -1 + t, 0.6 * t * t); };
  const auto a = [](double t) { return Vec3(-2 + 1.8 * t, 1.0, 1.2 * t); };
  std::vector<Vec3> pts;
  for (int i = 0; i <= 10; ++i) pts.push_back(p(0.2 * i));
  const UniformBspline f = UniformBspline::fit(pts, 0.2, v(0), v(2), a(0), a(2));
  const double r = 1.5;
  const UniformBspline s = f.stretched(r, v(0) / r, a(0) / (r * r));
  EXPECT_NEAR(s.duration(), r * f.duration(), 1e-12);
  for (double t = 0; t <= s.duration(); t += 0.05) EXPECT_LT((s.position(t) - p(t / r)).norm(), 1e-9) << t;
  EXPECT_LT((s.velocity(0) - v(0) / r).norm(), 1e-8);
  EXPECT_THROW(f.stretched(0.0, v(0), a(0)), Error);
}

TEST(UniformBspline, BadInputIsAClearError) {
  EXPECT_THROW(UniformBspline(std::vector<Vec3>(3, Vec3::Zero()), 0.1), Error);
  EXPECT_THROW(UniformBspline(std::vector<Vec3>(4, Vec3::Zero()), 0.0), Error);
  EXPECT_THROW(UniformBspline(std::vector<Vec3>(4, Vec3::Constant(std::nan(""))), 0.1), Error);
  EXPECT_THROW(UniformBspline::fit({Vec3::Zero()}, 0.1, {}, {}, {}, {}), Error);
  EXPECT_THROW(UniformBspline(std::vector<Vec3>(4, Vec3::Zero()), 0.1).derivative(0.0, 4), Error);
}

TEST(Trajectory, AQuinticOrTheTailOfABsplineSampledAlike) {
  State s, e;
  e.position = Vec3(4, 1, 0);
  const Quintic q(s, e, 2.0);
  const Trajectory tq = q;
  EXPECT_TRUE(tq.is_quintic());
  EXPECT_EQ(tq.position(0.7), q.position(0.7));
  EXPECT_EQ(tq.duration(), 2.0);
  Rng rng(6);
  const UniformBspline b(random_points(rng, 8), 0.5);
  const Trajectory tail(b, 0.8);
  EXPECT_FALSE(tail.is_quintic());
  EXPECT_THROW(tail.quintic(), Error);
  EXPECT_DOUBLE_EQ(tail.duration(), b.duration() - 0.8);
  EXPECT_EQ(tail.position(0.3), b.position(1.1));
  EXPECT_EQ(tail.state(0.3).acceleration, b.acceleration(1.1));
  EXPECT_THROW(Trajectory(b, b.duration() + 0.1), Error);
}

}  // namespace
}  // namespace saga
