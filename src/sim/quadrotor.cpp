#include "saga/sim/quadrotor.hpp"

#include <algorithm>
#include <cmath>

#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"

namespace saga::sim {

Mat3 hat(const Vec3& w) {
  Mat3 S;
  S << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return S;
}

Vec3 vee(const Mat3& S) { return Vec3(S(2, 1), S(0, 2), S(1, 0)); }

Mat3 exp_so3(const Vec3& w) {
  const double th = w.norm();
  const Mat3 K = hat(w);
  if (th < 1e-9) return Mat3::Identity() + K + 0.5 * K * K;
  return Mat3::Identity() + std::sin(th) / th * K + (1 - std::cos(th)) / (th * th) * K * K;
}

void QuadrotorParams::validate() const {
  if (!(mass_kg > 0) || !(inertia.minCoeff() > 0) || !(motor_time_constant_s > 0) || !(drag_coefficient >= 0) ||
      !(max_thrust_n > mass_kg * kGravity) || !(max_torque_nm > 0) || !(integration_dt_s > 0 && integration_dt_s <= 0.01))
    throw error("quadrotor parameters invalid: need mass, inertia, motor time constant, torque limit > 0, max thrust "
                "above the weight, and an integration step in (0, 0.01] s");
}

QuadrotorParams read_quadrotor_params(const Config& config) {
  QuadrotorParams p;
  std::vector<double> J{p.inertia.x(), p.inertia.y(), p.inertia.z()};
  SectionReader(config.section("quadrotor"), config.source() + ": quadrotor")
      .field("mass_kg", p.mass_kg)
      .field("inertia", J)
      .field("arm_m", p.arm_m)
      .field("motor_time_constant_s", p.motor_time_constant_s)
      .field("drag_coefficient", p.drag_coefficient)
      .field("max_thrust_n", p.max_thrust_n)
      .field("max_torque_nm", p.max_torque_nm)
      .field("integration_dt_s", p.integration_dt_s)
      .finish();
  if (J.size() != 3) throw error(config.source(), ": quadrotor.inertia needs 3 values");
  p.inertia = Vec3(J[0], J[1], J[2]);
  p.validate();
  return p;
}

ControllerGains read_controller_gains(const Config& config) {
  ControllerGains g;
  auto vec = [](const Vec3& v) { return std::vector<double>{v.x(), v.y(), v.z()}; };
  std::vector<double> kx = vec(g.kx), kv = vec(g.kv), kR = vec(g.kR), kOm = vec(g.kOm);
  SectionReader(config.section("controller"), config.source() + ": controller")
      .field("kx", kx).field("kv", kv).field("kR", kR).field("kOm", kOm).finish();
  for (const auto* v : {&kx, &kv, &kR, &kOm})
    if (v->size() != 3) throw error(config.source(), ": controller gains need 3 values each");
  g.kx = Vec3(kx[0], kx[1], kx[2]);
  g.kv = Vec3(kv[0], kv[1], kv[2]);
  g.kR = Vec3(kR[0], kR[1], kR[2]);
  g.kOm = Vec3(kOm[0], kOm[1], kOm[2]);
  return g;
}

Quadrotor::Quadrotor(const QuadrotorParams& params, const QuadrotorState& initial)
    : params_(params), state_(initial) {
  params_.validate();
}

QuadrotorState Quadrotor::hovering_at(const Vec3& position, double yaw_rad, const QuadrotorParams& params) {
  QuadrotorState s;
  s.position = position;
  s.R_wb = rot_z(yaw_rad);
  s.actual.thrust_n = params.mass_kg * kGravity;
  return s;
}

namespace {
struct Derivative {
  Vec3 dp, dv, domega;
  double dthrust;
  Vec3 dtorque;
};
}  // namespace

void Quadrotor::step(const Wrench& command_in, double duration_s) {
  Wrench cmd = command_in;
  cmd.thrust_n = std::clamp(cmd.thrust_n, 0.0, params_.max_thrust_n);
  for (int k = 0; k < 3; ++k) cmd.torque_nm(k) = std::clamp(cmd.torque_nm(k), -params_.max_torque_nm, params_.max_torque_nm);
  const Vec3 J = params_.inertia;
  const double m = params_.mass_kg, tau = params_.motor_time_constant_s, kd = params_.drag_coefficient;
  auto deriv = [&](const Vec3& v, const Mat3& R, const Vec3& w, double thrust, const Vec3& torque) {
    Derivative d;
    d.dp = v;
    d.dv = (R.col(2) * thrust - kd * v.norm() * v) / m - Vec3(0, 0, kGravity);
    const Vec3 Jw = J.cwiseProduct(w);
    d.domega = (torque - w.cross(Jw)).cwiseQuotient(J);
    d.dthrust = (cmd.thrust_n - thrust) / tau;
    d.dtorque = (cmd.torque_nm - torque) / tau;
    return d;
  };
  const int steps = std::max(1, static_cast<int>(std::lround(duration_s / params_.integration_dt_s)));
  const double h = duration_s / steps;
  QuadrotorState& s = state_;
  for (int i = 0; i < steps; ++i) {
    // Explicit midpoint (second order); attitude through the exponential map.
    const Derivative d1 = deriv(s.velocity, s.R_wb, s.omega_body, s.actual.thrust_n, s.actual.torque_nm);
    const Vec3 v_mid = s.velocity + 0.5 * h * d1.dv;
    const Vec3 w_mid = s.omega_body + 0.5 * h * d1.domega;
    const Mat3 R_mid = s.R_wb * exp_so3(0.5 * h * s.omega_body);
    const double f_mid = s.actual.thrust_n + 0.5 * h * d1.dthrust;
    const Vec3 t_mid = s.actual.torque_nm + 0.5 * h * d1.dtorque;
    const Derivative d2 = deriv(v_mid, R_mid, w_mid, f_mid, t_mid);
    s.position += h * v_mid;
    s.velocity += h * d2.dv;
    s.R_wb = s.R_wb * exp_so3(h * w_mid);
    s.omega_body += h * d2.domega;
    s.actual.thrust_n += h * d2.dthrust;
    s.actual.torque_nm += h * d2.dtorque;
    s.acceleration = d2.dv;
  }
  // Keep R a rotation (the exponential map only drifts by rounding).
  const Eigen::JacobiSVD<Mat3> svd(s.R_wb, Eigen::ComputeFullU | Eigen::ComputeFullV);
  s.R_wb = svd.matrixU() * svd.matrixV().transpose();
}

So3Controller::So3Controller(const QuadrotorParams& params, const ControllerGains& gains)
    : params_(params), gains_(gains) {}

Wrench So3Controller::compute(const QuadrotorState& s, const TrackingCommand& c) const {
  const double m = params_.mass_kg;
  const Vec3 e_p = c.position - s.position, e_v = c.velocity - s.velocity;
  // Desired force: PD on position and velocity plus feed-forward of the reference acceleration,
  // gravity and the drag the vehicle will meet at the reference velocity.
  Vec3 F = gains_.kx.cwiseProduct(e_p) + gains_.kv.cwiseProduct(e_v) + m * c.acceleration +
           Vec3(0, 0, m * kGravity) + params_.drag_coefficient * c.velocity.norm() * c.velocity;
  if (F.z() < 0.1 * m * kGravity) F.z() = 0.1 * m * kGravity;  // never command an inverted attitude
  Wrench w;
  w.thrust_n = F.dot(s.R_wb.col(2));
  const Vec3 b3 = F.normalized();
  const Vec3 heading(std::cos(c.yaw_rad), std::sin(c.yaw_rad), 0.0);
  Vec3 b2 = b3.cross(heading);
  if (b2.norm() < 1e-6) b2 = b3.cross(s.R_wb.col(0));
  b2.normalize();
  const Vec3 b1 = b2.cross(b3);
  Mat3 Rd;
  Rd.col(0) = b1;
  Rd.col(1) = b2;
  Rd.col(2) = b3;
  const Vec3 e_R = 0.5 * vee(Rd.transpose() * s.R_wb - s.R_wb.transpose() * Rd);
  const Vec3 e_w = s.omega_body;  // desired body rate taken as zero (the reference is smooth)
  const Vec3 Jw = params_.inertia.cwiseProduct(s.omega_body);
  w.torque_nm = -gains_.kR.cwiseProduct(e_R) - gains_.kOm.cwiseProduct(e_w) + s.omega_body.cross(Jw);
  return w;
}

}  // namespace saga::sim
