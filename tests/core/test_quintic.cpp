#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "saga/core/error.hpp"
#include "saga/core/polynomial.hpp"
#include "saga/core/quintic.hpp"
#include "saga/core/random.hpp"

namespace saga {
namespace {

State random_state(Rng& rng, double scale) {
  State s;
  for (int k = 0; k < 3; ++k) {
    s.position(k) = rng.uniform(-scale, scale);
    s.velocity(k) = rng.uniform(-scale, scale);
    s.acceleration(k) = rng.uniform(-scale, scale);
  }
  return s;
}

// Composite Simpson rule with n (even) intervals.
template <typename F>
double simpson(F f, double T, int n) {
  const double h = T / n;
  double s = f(0.0) + f(T);
  for (int i = 1; i < n; ++i) s += (i % 2 ? 4.0 : 2.0) * f(i * h);
  return s * h / 3.0;
}

TEST(Quintic, MeetsBoundaryStatesOverRandomCases) {
  Rng rng(1);
  for (int trial = 0; trial < 500; ++trial) {
    const State a = random_state(rng, 5.0), b = random_state(rng, 5.0);
    const double T = rng.uniform(0.3, 5.0);
    const Quintic q(a, b, T);
    EXPECT_LT((q.position(0) - a.position).norm(), 1e-9);
    EXPECT_LT((q.velocity(0) - a.velocity).norm(), 1e-9);
    EXPECT_LT((q.acceleration(0) - a.acceleration).norm(), 1e-9);
    EXPECT_LT((q.position(T) - b.position).norm(), 1e-9);
    EXPECT_LT((q.velocity(T) - b.velocity).norm(), 1e-9);
    EXPECT_LT((q.acceleration(T) - b.acceleration).norm(), 1e-9);
  }
}

TEST(Quintic, CoefficientsEqualGenericLinearSolve) {
  Rng rng(2);
  for (int trial = 0; trial < 300; ++trial) {
    const State a = random_state(rng, 5.0), b = random_state(rng, 5.0);
    const double T = rng.uniform(0.3, 5.0);
    const Quintic q(a, b, T);
    Eigen::Matrix<double, 6, 6> M = Eigen::Matrix<double, 6, 6>::Zero();
    for (int m = 0; m < 6; ++m) {
      M(0, m) = m == 0 ? 1 : 0;
      M(1, m) = m == 1 ? 1 : 0;
      M(2, m) = m == 2 ? 2 : 0;
      M(3, m) = std::pow(T, m);
      M(4, m) = m >= 1 ? m * std::pow(T, m - 1) : 0;
      M(5, m) = m >= 2 ? m * (m - 1) * std::pow(T, m - 2) : 0;
    }
    for (int k = 0; k < 3; ++k) {
      Eigen::Matrix<double, 6, 1> rhs;
      rhs << a.position(k), a.velocity(k), a.acceleration(k), b.position(k), b.velocity(k), b.acceleration(k);
      const Eigen::Matrix<double, 6, 1> c = M.fullPivLu().solve(rhs);
      for (int m = 0; m < 6; ++m) EXPECT_NEAR(q.coeffs()(k, m), c(m), 1e-9 * (1.0 + std::abs(c(m))));
    }
  }
}

TEST(Quintic, AnalyticIntegralsEqualDenseNumericalIntegration) {
  Rng rng(3);
  for (int trial = 0; trial < 100; ++trial) {
    const Quintic q(random_state(rng, 4.0), random_state(rng, 4.0), rng.uniform(0.5, 4.0));
    const double T = q.duration();
    const double jerk = simpson([&](double t) { return q.jerk(t).squaredNorm(); }, T, 4000);
    const double acc = simpson([&](double t) { return q.acceleration(t).squaredNorm(); }, T, 4000);
    EXPECT_NEAR(q.jerk_integral(), jerk, 1e-9 * (1.0 + jerk));
    EXPECT_NEAR(q.acceleration_integral(), acc, 1e-9 * (1.0 + acc));
  }
}

TEST(Quintic, MaximaEqualDenseSampling) {
  Rng rng(4);
  for (int trial = 0; trial < 100; ++trial) {
    const Quintic q(random_state(rng, 4.0), random_state(rng, 4.0), rng.uniform(0.5, 4.0));
    double vmax = 0, amax = 0;
    const int n = 50000;
    for (int i = 0; i <= n; ++i) {
      const double t = q.duration() * i / n;
      vmax = std::max(vmax, q.velocity(t).norm());
      amax = std::max(amax, q.acceleration(t).norm());
    }
    // Exact maxima are never below a sample, and dense samples come within the grid's error.
    EXPECT_GE(q.max_speed(), vmax * (1 - 1e-12));
    EXPECT_GE(q.max_acceleration(), amax * (1 - 1e-12));
    EXPECT_NEAR(q.max_speed(), vmax, 1e-6 * (1 + vmax));
    EXPECT_NEAR(q.max_acceleration(), amax, 1e-6 * (1 + amax));
  }
}

TEST(Quintic, StraightLineAtConstantSpeedHasNoJerk) {
  State a, b;
  a.velocity = Vec3(2, 0, 0);
  b.position = Vec3(4, 0, 0);
  b.velocity = Vec3(2, 0, 0);
  const Quintic q(a, b, 2.0);
  EXPECT_NEAR(q.jerk_integral(), 0.0, 1e-20);
  EXPECT_NEAR(q.max_speed(), 2.0, 1e-12);
  EXPECT_NEAR(q.position(1.0).x(), 2.0, 1e-12);
}

TEST(Quintic, RejectsBadInput) {
  State a, b;
  EXPECT_THROW(Quintic(a, b, 0.0), Error);
  EXPECT_THROW(Quintic(a, b, -1.0), Error);
  EXPECT_THROW(Quintic(a, b, std::nan("")), Error);
  b.velocity.x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(Quintic(a, b, 1.0), Error);
  try {
    Quintic(a, b, 1.0);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("end velocity"), std::string::npos) << e.what();
  }
}

TEST(Polynomial, RootsOfKnownProducts) {
  Rng rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + static_cast<int>(rng.below(6));
    std::vector<double> roots;
    std::vector<double> p{1.0};
    for (int i = 0; i < n; ++i) {
      roots.push_back(rng.uniform(-3, 3));
      p = poly::multiply(p, {-roots.back(), 1.0});
    }
    std::sort(roots.begin(), roots.end());
    // Skip near-double roots, which are ill-conditioned for any method.
    bool separated = true;
    for (int i = 1; i < n; ++i) separated = separated && roots[i] - roots[i - 1] > 1e-2;
    if (!separated) continue;
    const auto found = poly::real_roots_in(p, -3.5, 3.5);
    ASSERT_EQ(found.size(), roots.size());
    for (int i = 0; i < n; ++i) EXPECT_NEAR(found[i], roots[i], 1e-9);
  }
  EXPECT_TRUE(poly::real_roots_in({1.0, 0.0, 1.0}, -10, 10).empty());  // t^2 + 1
  EXPECT_NEAR(poly::integrate({1.0, 2.0, 3.0}, 2.0), 2.0 + 4.0 + 8.0, 1e-12);
  EXPECT_NEAR(poly::maximum_on({0.0, 2.0, -1.0}, 0.0, 3.0), 1.0, 1e-12);  // 2t - t^2 peaks at t = 1
}

}  // namespace
}  // namespace saga
