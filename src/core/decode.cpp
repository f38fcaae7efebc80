#include "saga/core/decode.hpp"

#include <algorithm>
#include <cmath>

#include "saga/core/error.hpp"

namespace saga {

MotionLimits MotionLimits::scaled(double ratio) const {
  if (!(ratio > 0.0) || !std::isfinite(ratio)) throw error("speed ratio must be > 0, got ", ratio);
  MotionLimits m = *this;
  m.max_speed_mps *= ratio;
  m.max_accel_mps2 *= ratio * ratio;
  return m;
}

void MotionLimits::validate() const {
  if (!(max_speed_mps > 0.0) || !std::isfinite(max_speed_mps))
    throw error("max_speed_mps must be > 0, got ", max_speed_mps);
  if (!(max_accel_mps2 > 0.0) || !std::isfinite(max_accel_mps2))
    throw error("max_accel_mps2 must be > 0, got ", max_accel_mps2);
}

double horizon_s(const LatticeConfig& lattice, const MotionLimits& limits) {
  limits.validate();
  return 2.0 * lattice.radius_m / limits.max_speed_mps;
}

State decode_anchor(const Anchor& anchor, const AnchorOutput& u, const LatticeConfig& lattice,
                    const MotionLimits& limits) {
  const double yaw = anchor.yaw_rad + u(0) * deg2rad(lattice.refine_yaw_deg);
  const double pitch = anchor.pitch_rad + u(1) * deg2rad(lattice.refine_pitch_deg);
  const double r = (u(2) + 1.0) * lattice.radius_m;
  State s;
  s.position = r * Vec3(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch));
  s.velocity = anchor.R_bp * (u.segment<3>(3) * limits.max_speed_mps);
  s.acceleration = anchor.R_bp * (u.segment<3>(6) * limits.max_accel_mps2);
  return s;
}

AnchorOutput encode_anchor(const Anchor& anchor, const State& terminal, const LatticeConfig& lattice,
                           const MotionLimits& limits) {
  const Vec3& p = terminal.position;
  const double r = p.norm();
  if (!(r > 0.0)) throw error("terminal position must be away from the vehicle to encode it");
  const double pitch = std::asin(std::clamp(p.z() / r, -1.0, 1.0));
  const double yaw = std::atan2(p.y(), p.x());
  AnchorOutput u;
  auto wrap = [](double a) { return std::remainder(a, 2.0 * kPi); };
  u(0) = lattice.refine_yaw_deg > 0 ? wrap(yaw - anchor.yaw_rad) / deg2rad(lattice.refine_yaw_deg) : 0.0;
  u(1) = lattice.refine_pitch_deg > 0 ? (pitch - anchor.pitch_rad) / deg2rad(lattice.refine_pitch_deg) : 0.0;
  u(2) = r / lattice.radius_m - 1.0;
  u.segment<3>(3) = anchor.R_bp.transpose() * terminal.velocity / limits.max_speed_mps;
  u.segment<3>(6) = anchor.R_bp.transpose() * terminal.acceleration / limits.max_accel_mps2;
  for (int k = 0; k < 9; ++k) {
    if (!(std::abs(u(k)) <= 1.0 + 1e-12))
      throw error("terminal state not expressible by anchor (", anchor.row, ", ", anchor.col,
                  "): normalised output ", k, " = ", u(k), " outside [-1, 1]");
  }
  return u;
}

}  // namespace saga

namespace saga {

Observation normalize_observation(const Vec3& v, const Vec3& a, const Vec3& g, const MotionLimits& limits,
                                  double goal_scale_m) {
  if (!v.allFinite() || !a.allFinite() || !g.allFinite())
    throw error("observation must be finite: velocity (", v.transpose(), "), acceleration (", a.transpose(),
                "), goal (", g.transpose(), ")");
  Observation o;
  o.segment<3>(0) = v / limits.max_speed_mps;
  o.segment<3>(3) = a / limits.max_accel_mps2;
  o.segment<3>(6) = g / std::max(g.norm(), goal_scale_m);
  return o;
}

}  // namespace saga

namespace saga {

void normalize_depth(const float* depth, int width, int height, double max_depth_m, float* out) {
  const float inv = static_cast<float>(1.0 / max_depth_m);
  const size_t n = static_cast<size_t>(width) * height;
  for (size_t k = 0; k < n; ++k) {
    const float d = depth[k];
    if (std::isnan(d) || d >= max_depth_m) {
      out[k] = 1.0f;  // no return: as far as the sensor sees (YOPO: NaN -> 1)
    } else if (d < 0.0f) {
      throw error("depth pixel ", k % width, ",", k / width, " is negative (", d, " m)");
    } else {
      out[k] = d * inv;
    }
  }
}

}  // namespace saga
