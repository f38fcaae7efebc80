#pragma once
// Geometric decoding of the network's normalised outputs into body-frame terminal states
// (paper: "Geometric Decoding"; as YOPO decodes).
//   d_yaw = u0 * refine_yaw, d_pitch = u1 * refine_pitch, r = (u2 + 1) * R,
//   p_b = r [cos(b+db)cos(a+da), cos(b+db)sin(a+da), sin(b+db)],
//   v_b = R_bp (u3..5 * v_max), a_b = R_bp (u6..8 * a_max).
#include <Eigen/Core>

#include "saga/core/anchor_lattice.hpp"
#include "saga/core/types.hpp"

namespace saga {

using AnchorOutput = Eigen::Matrix<double, 9, 1>;  // u in [-1, 1]^9

struct MotionLimits {
  double max_speed_mps = 6.0;    // v_max: scales the velocity outputs
  double max_accel_mps2 = 6.0;   // a_max: scales the acceleration outputs

  // YOPO's speed change without retraining: v *= ratio, a *= ratio^2.
  MotionLimits scaled(double ratio) const;
  void validate() const;
};

// Horizon of every candidate: T = 2R / v_max (s).
double horizon_s(const LatticeConfig& lattice, const MotionLimits& limits);

// Terminal state in the body frame for anchor `anchor` and outputs `u`.
State decode_anchor(const Anchor& anchor, const AnchorOutput& u, const LatticeConfig& lattice,
                    const MotionLimits& limits);

// The inverse: the outputs that decode to `terminal` for this anchor. Throws saga::Error when
// the state is outside what the anchor can express (refinement, radius or limits exceeded).
AnchorOutput encode_anchor(const Anchor& anchor, const State& terminal,
                           const LatticeConfig& lattice, const MotionLimits& limits);

}  // namespace saga

namespace saga {

// The network's state input o = [v_b / v_max, a_b / a_max, g_b / max(|g_b|, goal_scale)]
// (as YOPO), all body frame. Throws saga::Error on non-finite input.
using Observation = Eigen::Matrix<double, 9, 1>;
Observation normalize_observation(const Vec3& velocity_body, const Vec3& accel_body, const Vec3& goal_body,
                                  const MotionLimits& limits, double goal_scale_m = 10.0);

// The network's depth input: metres (row-major, +inf or NaN for no return) -> [0, 1] as
// d / max_depth, clamped, no return -> 1 (YOPO: NaN -> 1). Throws saga::Error naming a negative
// pixel.
void normalize_depth(const float* depth_m, int width, int height, double max_depth_m, float* out);

}  // namespace saga
