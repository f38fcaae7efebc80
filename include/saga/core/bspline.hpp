#pragma once
// Uniform cubic B-splines, the trajectories of Ego-planner and Fast-planner (Zhou et al. 2021, 2019):
// control points q_0..q_{N-1} and one knot span dt; the curve is defined on [0, (N - 3) dt], each
// span a cubic in its four control points,
//   p(s) = [1 s s^2 s^3] M [q_i q_{i+1} q_{i+2} q_{i+3}]^T / 6,  s in [0, 1).
// Its derivatives are B-splines of the differences: velocity control points (q_{i+1} - q_i) / dt,
// acceleration (q_{i+2} - 2 q_{i+1} + q_i) / dt^2, the quantities the planners' feasibility and
// smoothness costs are written in.
#include <vector>

#include "saga/core/quintic.hpp"
#include "saga/core/types.hpp"

namespace saga {

class UniformBspline {
 public:
  UniformBspline() = default;
  // Throws saga::Error for fewer than 4 control points, a non-finite one, or dt not > 0.
  UniformBspline(std::vector<Vec3> control_points, double dt);

  // Least-squares fit through K + 1 points sampled every `dt` (at least 2), with the given
  // velocity and acceleration at both ends (Ego-planner's parameterisation): K + 3 control points
  // with (q_i + 4 q_{i+1} + q_{i+2}) / 6 = p_i, the end velocities (q_{i+2} - q_i) / (2 dt) and
  // accelerations (q_i - 2 q_{i+1} + q_{i+2}) / dt^2 as rows of the same system.
  static UniformBspline fit(const std::vector<Vec3>& points, double dt, const Vec3& start_velocity,
                            const Vec3& end_velocity, const Vec3& start_acceleration, const Vec3& end_acceleration);
  // The fit of a quintic sampled every `dt` or finer (ceil(T / dt) spans).
  static UniformBspline from_quintic(const Quintic& q, double dt);

  double duration() const { return (static_cast<double>(q_.size()) - 3.0) * dt_; }
  double knot_span() const { return dt_; }
  const std::vector<Vec3>& control_points() const { return q_; }
  std::vector<Vec3>& control_points() { return q_; }
  void set_knot_span(double dt);  // a new time allocation, the same control points
  // The same path flown `ratio` times slower: fitted through its knot points with the knot span
  // times ratio, starting with velocity v0 and acceleration a0, its end state slowed by ratio
  // (the classical planners' time re-allocation, keeping the vehicle's start state).
  UniformBspline stretched(double ratio, const Vec3& v0, const Vec3& a0) const;

  // Position and its derivatives at t, clamped to [0, duration()].
  Vec3 position(double t) const { return derivative(t, 0); }
  Vec3 velocity(double t) const { return derivative(t, 1); }
  Vec3 acceleration(double t) const { return derivative(t, 2); }
  Vec3 jerk(double t) const { return derivative(t, 3); }
  State state(double t) const;
  Vec3 derivative(double t, int order) const;

  // The largest |component| of the velocity and acceleration control points: bounds of the
  // curve's per-axis speed and acceleration (the convex hull property).
  double max_axis_velocity() const;
  double max_axis_acceleration() const;

 private:
  std::vector<Vec3> q_;
  double dt_ = 1.0;
};

}  // namespace saga
