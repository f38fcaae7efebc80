#include "saga/world/camera.hpp"

#include <cmath>

#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/world/stereo_depth.hpp"

namespace saga::world {

void World::render_depth(const PinholeView& view, std::vector<float>& depth) const {
  depth.resize(static_cast<size_t>(view.width) * view.height);
  for (int v = 0; v < view.height; ++v) {
    for (int u = 0; u < view.width; ++u) {
      const auto t = raycast(view.origin, view.direction(u, v), view.max_depth_m);
      depth[static_cast<size_t>(v) * view.width + u] = t ? static_cast<float>(*t) : DepthImage::kNoHit;
    }
  }
}

double CameraIntrinsics::fx() const { return 0.5 * width / std::tan(0.5 * deg2rad(hfov_deg)); }

void CameraIntrinsics::validate() const {
  if (width < 1 || height < 1 || width > 8192 || height > 8192)
    throw error("camera size must be between 1x1 and 8192x8192 pixels, got ", width, "x", height);
  if (!(hfov_deg > 1.0 && hfov_deg < 179.0))
    throw error("camera hfov_deg must be in (1, 179), got ", hfov_deg);
}

void CameraConfig::validate() const {
  intrinsics.validate();
  if (!(max_range_m > 0.0) || !std::isfinite(max_range_m))
    throw error("camera max_range_m must be > 0, got ", max_range_m);
  if (!(std::abs(pitch_deg) < 90.0)) throw error("camera pitch_deg must be in (-90, 90), got ", pitch_deg);
  require_finite(offset_body, "camera offset_body");
  if (!(noise.dropout_probability >= 0.0 && noise.dropout_probability <= 1.0))
    throw error("camera noise dropout_probability must be in [0, 1], got ", noise.dropout_probability);
  if (!(noise.sigma_base_m >= 0.0) || !(noise.sigma_per_m2 >= 0.0))
    throw error("camera noise sigmas must be >= 0, got ", noise.sigma_base_m, " and ", noise.sigma_per_m2);
  stereo.validate("camera.stereo.");
}

CameraConfig read_camera(const Config& config) {
  CameraConfig c;
  const YAML::Node node = config.section("camera");
  std::vector<double> offset{c.offset_body.x(), c.offset_body.y(), c.offset_body.z()};
  YAML::Node noise = node["noise"], stereo = node["stereo"];
  SectionReader(node, config.source() + ": camera")
      .field("width", c.intrinsics.width)
      .field("height", c.intrinsics.height)
      .field("hfov_deg", c.intrinsics.hfov_deg)
      .field("max_range_m", c.max_range_m)
      .field("pitch_deg", c.pitch_deg)
      .field("offset_body", offset)
      .field("noise", noise)
      .field("stereo", stereo)
      .finish();
  if (offset.size() != 3) throw error(config.source(), ": camera.offset_body must have 3 values");
  c.offset_body = Vec3(offset[0], offset[1], offset[2]);
  SectionReader(noise, config.source() + ": camera.noise")
      .field("enabled", c.noise.enabled)
      .field("sigma_base_m", c.noise.sigma_base_m)
      .field("sigma_per_m2", c.noise.sigma_per_m2)
      .field("dropout_probability", c.noise.dropout_probability)
      .finish();
  StereoDepthConfig& st = c.stereo;
  SectionReader(stereo, config.source() + ": camera.stereo")
      .field("enabled", st.enabled)
      .field("baseline_m", st.baseline_m)
      .field("subpixel_px", st.subpixel_px)
      .field("min_range_m", st.min_range_m)
      .field("cutoff_m", st.cutoff_m)
      .field("dropout_start_m", st.dropout_start_m)
      .field("dropout_full_m", st.dropout_full_m)
      .field("dropout_probability", st.dropout_probability)
      .field("grazing_limit_deg", st.grazing_limit_deg)
      .field("hole_probability", st.hole_probability)
      .field("false_near_probability", st.false_near_probability)
      .field("quantum_m", st.quantum_m)
      .field("shadow", st.shadow)
      .finish();
  c.validate();
  return c;
}

DepthCamera::DepthCamera(const CameraConfig& config) : config_(config) { config_.validate(); }

PinholeView DepthCamera::view(const Pose& pose) const {
  require_finite(pose.position, "camera pose position");
  if (!std::isfinite(pose.yaw_rad) || !std::isfinite(pose.pitch_rad) || !std::isfinite(pose.roll_rad))
    throw error("camera pose angles must be finite");
  const Mat3 R_wb = world_from_body(pose);
  PinholeView v;
  v.width = config_.intrinsics.width;
  v.height = config_.intrinsics.height;
  v.fx = config_.intrinsics.fx();
  v.fy = config_.intrinsics.fy();
  v.cx = config_.intrinsics.cx();
  v.cy = config_.intrinsics.cy();
  v.origin = pose.position + R_wb * config_.offset_body;
  v.R_wo = R_wb * body_from_optical(deg2rad(config_.pitch_deg));
  v.max_depth_m = config_.max_range_m;
  return v;
}

void DepthCamera::render_into(const World& world, const Pose& pose, DepthImage& out) const {
  const PinholeView v = view(pose);
  out.width = v.width;
  out.height = v.height;
  world.render_depth(v, out.depth);
}

DepthImage DepthCamera::render(const World& world, const Pose& pose) const {
  DepthImage img;
  render_into(world, pose, img);
  return img;
}

DepthImage DepthCamera::render(const World& world, const Pose& pose, Rng* rng) const {
  DepthImage img = render(world, pose);
  if (rng == nullptr) return img;
  if (config_.stereo.enabled) apply_stereo_errors(config_.stereo, config_.intrinsics, img, *rng);
  if (!config_.noise.enabled) return img;
  const DepthNoise& n = config_.noise;
  for (float& d : img.depth) {
    if (!DepthImage::is_hit(d)) continue;
    if (rng->bernoulli(n.dropout_probability)) {
      d = DepthImage::kNoHit;
      continue;
    }
    const double sigma = n.sigma_base_m + n.sigma_per_m2 * d * d;
    const double noisy = d + rng->normal(0.0, sigma);
    d = (noisy > 0.0 && noisy < config_.max_range_m) ? static_cast<float>(noisy) : DepthImage::kNoHit;
  }
  return img;
}

}  // namespace saga::world
