#include "saga/core/bspline.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

#include "saga/core/error.hpp"

namespace saga {

UniformBspline::UniformBspline(std::vector<Vec3> control_points, double dt) : q_(std::move(control_points)), dt_(dt) {
  if (q_.size() < 4) throw error("a cubic B-spline needs at least 4 control points, got ", q_.size());
  for (const Vec3& q : q_)
    if (!q.allFinite()) throw error("B-spline control point (", q.transpose(), ") is not finite");
  set_knot_span(dt);
}

void UniformBspline::set_knot_span(double dt) {
  if (!(dt > 0) || !std::isfinite(dt)) throw error("B-spline knot span must be > 0 s, got ", dt);
  dt_ = dt;
}

Vec3 UniformBspline::derivative(double t, int order) const {
  if (q_.empty()) throw error("B-spline: no control points");
  if (order < 0 || order > 3) throw error("B-spline: derivative order ", order, " (expected 0 to 3)");
  const double T = duration();
  const double tc = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, T);
  int i = std::min(static_cast<int>(std::floor(tc / dt_)), static_cast<int>(q_.size()) - 4);
  const double s = tc / dt_ - i;
  // Basis weights of q_i..q_{i+3} for the position and its derivatives in s.
  double w[4];
  switch (order) {
    case 0:
      w[0] = (1 - s) * (1 - s) * (1 - s) / 6;
      w[1] = (3 * s * s * s - 6 * s * s + 4) / 6;
      w[2] = (-3 * s * s * s + 3 * s * s + 3 * s + 1) / 6;
      w[3] = s * s * s / 6;
      break;
    case 1:
      w[0] = -(1 - s) * (1 - s) / 2;
      w[1] = (3 * s * s - 4 * s) / 2;
      w[2] = (-3 * s * s + 2 * s + 1) / 2;
      w[3] = s * s / 2;
      break;
    case 2:
      w[0] = 1 - s;
      w[1] = 3 * s - 2;
      w[2] = -3 * s + 1;
      w[3] = s;
      break;
    default:
      w[0] = -1, w[1] = 3, w[2] = -3, w[3] = 1;
  }
  Vec3 p = Vec3::Zero();
  for (int k = 0; k < 4; ++k) p += w[k] * q_[static_cast<size_t>(i + k)];
  return p / std::pow(dt_, order);
}

State UniformBspline::state(double t) const {
  State s;
  s.position = position(t);
  s.velocity = velocity(t);
  s.acceleration = acceleration(t);
  return s;
}

double UniformBspline::max_axis_velocity() const {
  double m = 0;
  for (size_t i = 0; i + 1 < q_.size(); ++i) m = std::max(m, ((q_[i + 1] - q_[i]) / dt_).cwiseAbs().maxCoeff());
  return m;
}

double UniformBspline::max_axis_acceleration() const {
  double m = 0;
  for (size_t i = 0; i + 2 < q_.size(); ++i)
    m = std::max(m, ((q_[i + 2] - 2 * q_[i + 1] + q_[i]) / (dt_ * dt_)).cwiseAbs().maxCoeff());
  return m;
}

UniformBspline UniformBspline::fit(const std::vector<Vec3>& points, double dt, const Vec3& v0, const Vec3& v1,
                                   const Vec3& a0, const Vec3& a1) {
  if (points.size() < 2) throw error("B-spline fit needs at least 2 points, got ", points.size());
  if (!(dt > 0) || !std::isfinite(dt)) throw error("B-spline fit: the sample spacing must be > 0 s, got ", dt);
  for (const Vec3& p : points)
    if (!p.allFinite()) throw error("B-spline fit: point (", p.transpose(), ") is not finite");
  if (!v0.allFinite() || !v1.allFinite() || !a0.allFinite() || !a1.allFinite())
    throw error("B-spline fit: the end velocities and accelerations must be finite");
  const int K = static_cast<int>(points.size()) - 1, n = K + 3;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(K + 5, n);
  Eigen::MatrixXd b(K + 5, 3);
  for (int i = 0; i <= K; ++i) {
    A(i, i) = 1.0 / 6, A(i, i + 1) = 4.0 / 6, A(i, i + 2) = 1.0 / 6;
    b.row(i) = points[static_cast<size_t>(i)].transpose();
  }
  const auto velocity_row = [&](int row, int i, const Vec3& v) {
    A(row, i) = -0.5 / dt, A(row, i + 2) = 0.5 / dt;
    b.row(row) = v.transpose();
  };
  const auto acceleration_row = [&](int row, int i, const Vec3& a) {
    A(row, i) = 1 / (dt * dt), A(row, i + 1) = -2 / (dt * dt), A(row, i + 2) = 1 / (dt * dt);
    b.row(row) = a.transpose();
  };
  velocity_row(K + 1, 0, v0);
  velocity_row(K + 2, K, v1);
  acceleration_row(K + 3, 0, a0);
  acceleration_row(K + 4, K, a1);
  const Eigen::MatrixXd Q = A.colPivHouseholderQr().solve(b);
  std::vector<Vec3> q(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) q[static_cast<size_t>(i)] = Q.row(i).transpose();
  return UniformBspline(std::move(q), dt);
}

UniformBspline UniformBspline::stretched(double ratio, const Vec3& v0, const Vec3& a0) const {
  if (!(ratio > 0) || !std::isfinite(ratio)) throw error("B-spline stretch: the ratio must be > 0, got ", ratio);
  std::vector<Vec3> pts;
  const int spans = static_cast<int>(q_.size()) - 3;
  for (int k = 0; k <= spans; ++k) pts.push_back(position(dt_ * k));
  return fit(pts, dt_ * ratio, v0, velocity(duration()) / ratio, a0, acceleration(duration()) / (ratio * ratio));
}

UniformBspline UniformBspline::from_quintic(const Quintic& quintic, double dt) {
  if (!(dt > 0) || !std::isfinite(dt)) throw error("B-spline from a quintic: the span must be > 0 s, got ", dt);
  const double T = quintic.duration();
  const int spans = std::max(1, static_cast<int>(std::ceil(T / dt - 1e-9)));
  const double ts = T / spans;
  std::vector<Vec3> points;
  for (int i = 0; i <= spans; ++i) points.push_back(quintic.position(ts * i));
  return fit(points, ts, quintic.velocity(0), quintic.velocity(T), quintic.acceleration(0), quintic.acceleration(T));
}

}  // namespace saga
