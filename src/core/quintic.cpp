#include "saga/core/quintic.hpp"

#include <cmath>
#include <vector>

#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/core/polynomial.hpp"

namespace saga {

Eigen::Matrix<double, 6, 1> quintic_axis(double p0, double v0, double a0, double p1, double v1,
                                         double a1, double T) {
  // Closed-form solution of the 3x3 system left after c0 = p0, c1 = v0, c2 = a0 / 2.
  const double T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
  const double dp = p1 - p0;
  Eigen::Matrix<double, 6, 1> c;
  c(0) = p0;
  c(1) = v0;
  c(2) = 0.5 * a0;
  c(3) = (20.0 * dp - (8.0 * v1 + 12.0 * v0) * T - (3.0 * a0 - a1) * T2) / (2.0 * T3);
  c(4) = (-30.0 * dp + (14.0 * v1 + 16.0 * v0) * T + (3.0 * a0 - 2.0 * a1) * T2) / (2.0 * T4);
  c(5) = (12.0 * dp - 6.0 * (v1 + v0) * T + (a1 - a0) * T2) / (2.0 * T5);
  return c;
}

Quintic::Quintic(const State& start, const State& end, double duration_s) : duration_s_(duration_s) {
  if (!(duration_s > 0.0) || !std::isfinite(duration_s))
    throw error("quintic duration must be > 0 s, got ", duration_s);
  require_finite(start.position, "quintic start position");
  require_finite(start.velocity, "quintic start velocity");
  require_finite(start.acceleration, "quintic start acceleration");
  require_finite(end.position, "quintic end position");
  require_finite(end.velocity, "quintic end velocity");
  require_finite(end.acceleration, "quintic end acceleration");
  for (int k = 0; k < 3; ++k) {
    coeffs_.row(k) = quintic_axis(start.position(k), start.velocity(k), start.acceleration(k),
                                  end.position(k), end.velocity(k), end.acceleration(k), duration_s)
                         .transpose();
  }
}

Quintic::Quintic(const QuinticCoeffs& coeffs, double duration_s) : coeffs_(coeffs), duration_s_(duration_s) {
  if (!(duration_s > 0.0) || !std::isfinite(duration_s))
    throw error("quintic duration must be > 0 s, got ", duration_s);
  if (!coeffs.allFinite()) throw error("quintic coefficients must be finite");
}

namespace {
// Row of d^n/dt^n t^m for m = 0..5 at t.
Eigen::Matrix<double, 6, 1> basis(double t, int n) {
  Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
  for (int m = n; m < 6; ++m) {
    double f = 1.0;
    for (int k = 0; k < n; ++k) f *= (m - k);
    b(m) = f * std::pow(t, m - n);
  }
  return b;
}

std::vector<double> axis_derivative(const QuinticCoeffs& c, int axis, int order) {
  std::vector<double> p(6);
  for (int m = 0; m < 6; ++m) p[m] = c(axis, m);
  for (int k = 0; k < order; ++k) p = poly::derivative(p);
  return p;
}

// Sum over axes of the square of the order-th derivative, as one polynomial in t.
std::vector<double> squared_norm(const QuinticCoeffs& c, int order) {
  std::vector<double> s;
  for (int k = 0; k < 3; ++k) {
    const auto d = axis_derivative(c, k, order);
    s = poly::add(s, poly::multiply(d, d));
  }
  return s;
}
}  // namespace

Vec3 Quintic::position(double t) const { return coeffs_ * basis(t, 0); }
Vec3 Quintic::velocity(double t) const { return coeffs_ * basis(t, 1); }
Vec3 Quintic::acceleration(double t) const { return coeffs_ * basis(t, 2); }
Vec3 Quintic::jerk(double t) const { return coeffs_ * basis(t, 3); }

State Quintic::state(double t) const {
  State s;
  s.position = position(t);
  s.velocity = velocity(t);
  s.acceleration = acceleration(t);
  return s;
}

double Quintic::jerk_integral() const { return poly::integrate(squared_norm(coeffs_, 3), duration_s_); }
double Quintic::acceleration_integral() const {
  return poly::integrate(squared_norm(coeffs_, 2), duration_s_);
}
double Quintic::max_speed() const {
  return std::sqrt(std::max(0.0, poly::maximum_on(squared_norm(coeffs_, 1), 0.0, duration_s_)));
}
double Quintic::max_acceleration() const {
  return std::sqrt(std::max(0.0, poly::maximum_on(squared_norm(coeffs_, 2), 0.0, duration_s_)));
}

}  // namespace saga
