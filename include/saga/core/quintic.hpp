#pragma once
// One quintic polynomial per axis from (p, v, a) at t = 0 to (p, v, a) at t = T
// (paper: "Polynomial Trajectory Recovery"). Coefficients in increasing powers c0..c5.
#include <Eigen/Core>

#include "saga/core/types.hpp"

namespace saga {

using QuinticCoeffs = Eigen::Matrix<double, 3, 6>;  // row k = axis k, column m = power m

class Quintic {
 public:
  Quintic() = default;
  // Solves the boundary-value problem in closed form. Throws saga::Error for T <= 0 or
  // non-finite boundary states.
  Quintic(const State& start, const State& end, double duration_s);
  // From known coefficients (e.g. a network's batched solve).
  Quintic(const QuinticCoeffs& coeffs, double duration_s);

  double duration() const { return duration_s_; }
  const QuinticCoeffs& coeffs() const { return coeffs_; }

  Vec3 position(double t) const;
  Vec3 velocity(double t) const;
  Vec3 acceleration(double t) const;
  Vec3 jerk(double t) const;
  State state(double t) const;

  // Exact integral of |jerk|^2 over [0, T] (m^2/s^5).
  double jerk_integral() const;
  // Exact integral of |acceleration|^2 over [0, T] (m^2/s^3).
  double acceleration_integral() const;
  // Exact maximum of |velocity| and |acceleration| over [0, T].
  double max_speed() const;
  double max_acceleration() const;

 private:
  QuinticCoeffs coeffs_ = QuinticCoeffs::Zero();
  double duration_s_ = 0.0;
};

// Coefficients of one axis in closed form, c0..c5.
Eigen::Matrix<double, 6, 1> quintic_axis(double p0, double v0, double a0, double p1, double v1,
                                         double a1, double T);

}  // namespace saga
