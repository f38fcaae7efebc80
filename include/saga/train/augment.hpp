#pragma once
// The motion-state augmentation of YOPO (Lu et al., RA-L 2024), drawn per sample at training time:
// velocity, acceleration and goal in the yaw-aligned level frame, then rotated into the body
// frame of the sample's (rolled and pitched) pose; and, not the paper's, the stereo camera's
// errors on a share of the depth images.
#include <cstdint>
#include <vector>

#include "saga/core/config.hpp"
#include "saga/core/decode.hpp"
#include "saga/core/random.hpp"
#include "saga/world/camera.hpp"

namespace saga::train {

struct AugmentConfig {
  double vx_offset = 1.2;              // vx = offset v_max - v_max LogNormal(ln mu, ln sigma)
  double vx_lognormal_mu = 0.6;
  double vx_lognormal_sigma = 2.0;
  double vy_sigma = 0.45, vz_sigma = 0.3;      // x v_max
  double a_sigma_xy = 0.5, a_sigma_z = 0.3;    // x a_max
  double limit = 1.2;                          // |v| < limit v_max, |a| < limit a_max
  double goal_length_m = 10.0;
  double goal_yaw_sigma_deg = 20.0, goal_pitch_sigma_deg = 10.0;
  double goal_pull_probability = 0.1;          // goal drawn closer, length U(goal_pull_min_m, goal_length)
  double goal_pull_min_m = 0.0;                // YOPO: U(0, 10 m) (the first experiments used 1)
  // Not the paper's: this share of the training samples sees its depth through the stereo camera
  // model (camera.stereo's parameters, saga/world/stereo_depth.hpp), as sensors.profile=d435 flies
  // it; 0 = none. Held-out measures stay on the exact depth.
  double stereo_share = 0.0;
  world::StereoDepthConfig stereo;             // camera.stereo
  double hfov_deg = 90.0;                      // camera.hfov_deg: the model's focal length
};

AugmentConfig read_augment_config(const Config& config);

struct MotionSample {
  Vec3 velocity_body = Vec3::Zero();
  Vec3 accel_body = Vec3::Zero();
  Vec3 goal_body = Vec3::UnitX();
};

// The depth of one training sample (width x height, metres), through the stereo model with
// probability c.stereo_share, seeded by `seed` (nothing drawn and nothing changed at share 0).
void sense_depth(std::vector<float>& depth_m, int width, int height, const AugmentConfig& c, std::uint64_t seed);

MotionSample draw_motion(Rng& rng, const Pose& pose, const MotionLimits& limits, const AugmentConfig& config);

}  // namespace saga::train
