#include "saga/train/augment.hpp"

#include <cmath>

#include <algorithm>

#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/world/stereo_depth.hpp"

namespace saga::train {

AugmentConfig read_augment_config(const Config& config) {
  AugmentConfig c;
  SectionReader(config.section("augment"), config.source() + ": augment")
      .field("vx_offset", c.vx_offset)
      .field("vx_lognormal_mu", c.vx_lognormal_mu)
      .field("vx_lognormal_sigma", c.vx_lognormal_sigma)
      .field("vy_sigma", c.vy_sigma)
      .field("vz_sigma", c.vz_sigma)
      .field("a_sigma_xy", c.a_sigma_xy)
      .field("a_sigma_z", c.a_sigma_z)
      .field("limit", c.limit)
      .field("goal_length_m", c.goal_length_m)
      .field("goal_yaw_sigma_deg", c.goal_yaw_sigma_deg)
      .field("goal_pitch_sigma_deg", c.goal_pitch_sigma_deg)
      .field("goal_pull_probability", c.goal_pull_probability)
      .field("goal_pull_min_m", c.goal_pull_min_m)
      .field("stereo_share", c.stereo_share)
      .finish();
  require_in_range(config.source() + ": augment.", "stereo_share", c.stereo_share, 0.0, 1.0);
  const world::CameraConfig camera = world::read_camera(config);
  c.stereo = camera.stereo;
  c.stereo.enabled = c.stereo_share > 0.0;
  c.hfov_deg = camera.intrinsics.hfov_deg;
  if (!(c.goal_length_m > 0.0) || !std::isfinite(c.goal_length_m))
    throw error(config.source(), ": augment.goal_length_m must be finite and > 0, got ", c.goal_length_m);
  if (!(c.goal_pull_min_m >= 0.0 && c.goal_pull_min_m <= c.goal_length_m))
    throw error(config.source(), ": augment.goal_pull_min_m must be in [0, goal_length_m = ", c.goal_length_m, "], got ",
                c.goal_pull_min_m);
  if (!(c.goal_pull_probability >= 0.0 && c.goal_pull_probability <= 1.0))
    throw error(config.source(), ": augment.goal_pull_probability must be in [0, 1], got ", c.goal_pull_probability);
  return c;
}

void sense_depth(std::vector<float>& depth_m, int width, int height, const AugmentConfig& c, std::uint64_t seed) {
  if (!(c.stereo_share > 0.0)) return;
  Rng rng(derive_seed(seed, 0x73746572656f));
  if (!rng.bernoulli(c.stereo_share)) return;
  if (depth_m.size() != static_cast<size_t>(width) * static_cast<size_t>(height))
    throw error("a ", width, "x", height, " depth image has ", depth_m.size(), " pixels");
  world::DepthImage img;
  img.width = width;
  img.height = height;
  img.depth = std::move(depth_m);
  world::CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.hfov_deg = c.hfov_deg;
  world::apply_stereo_errors(c.stereo, k, img, rng);
  depth_m = std::move(img.depth);
}

MotionSample draw_motion(Rng& rng, const Pose& pose, const MotionLimits& limits, const AugmentConfig& c) {
  const double vmax = limits.max_speed_mps, amax = limits.max_accel_mps2;
  Vec3 v;
  for (int tries = 0;; ++tries) {
    double vx = 0.0;
    for (int k = 0; k < 100; ++k) {  // "kept if > 0": redraw until positive
      const double ln = std::exp(rng.normal(std::log(c.vx_lognormal_mu), std::log(c.vx_lognormal_sigma)));
      vx = c.vx_offset * vmax - vmax * ln;
      if (vx > 0.0) break;
      vx = 0.0;
    }
    // One draw a statement, z before y (and below, z, y, x): GCC's order of the
    // once-unsequenced arguments, so that training draws the same states with either compiler.
    const double vz = rng.normal(0.0, c.vz_sigma * vmax);
    const double vy = rng.normal(0.0, c.vy_sigma * vmax);
    v = Vec3(vx, vy, vz);
    if (v.norm() < c.limit * vmax || tries > 100) break;
  }
  if (v.norm() >= c.limit * vmax) v *= (c.limit * vmax * 0.999) / v.norm();
  Vec3 a;
  for (int tries = 0;; ++tries) {
    const double az = rng.normal(0.0, c.a_sigma_z * amax);
    const double ay = rng.normal(0.0, c.a_sigma_xy * amax);
    const double ax = rng.normal(0.0, c.a_sigma_xy * amax);
    a = Vec3(ax, ay, az);
    if (a.norm() < c.limit * amax || tries > 100) break;
  }
  if (a.norm() >= c.limit * amax) a *= (c.limit * amax * 0.999) / a.norm();
  const double gy = rng.normal(0.0, deg2rad(c.goal_yaw_sigma_deg));
  const double gp = rng.normal(0.0, deg2rad(c.goal_pitch_sigma_deg));
  double len = c.goal_length_m;
  // A goal at the vehicle has no direction: the shortest length drawn is 1 mm.
  if (rng.bernoulli(c.goal_pull_probability)) len = std::max(1e-3, rng.uniform(c.goal_pull_min_m, c.goal_length_m));
  const Vec3 g = len * Vec3(std::cos(gp) * std::cos(gy), std::cos(gp) * std::sin(gy), std::sin(gp));
  // Level (yaw-aligned) frame -> body frame: undo the pose's pitch and roll.
  Pose level;
  level.pitch_rad = pose.pitch_rad;
  level.roll_rad = pose.roll_rad;
  const Mat3 R_bl = world_from_body(level).transpose();
  return {R_bl * v, R_bl * a, R_bl * g};
}

}  // namespace saga::train
