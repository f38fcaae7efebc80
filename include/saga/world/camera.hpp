#pragma once
// Pinhole depth camera: occlusion-correct z-depth from any vehicle attitude, an extrinsic pitch
// on the body, a maximum range, and an optional seeded noise model.
#include <limits>
#include <vector>

#include "saga/core/config.hpp"
#include "saga/core/random.hpp"
#include "saga/world/world.hpp"

namespace saga::world {

struct CameraIntrinsics {
  int width = 160;           // px
  int height = 96;           // px
  double hfov_deg = 90.0;    // horizontal field of view; square pixels (fy = fx)

  double fx() const;
  double fy() const { return fx(); }
  double cx() const { return 0.5 * width; }
  double cy() const { return 0.5 * height; }
  void validate() const;
};

struct DepthNoise {
  bool enabled = false;
  double sigma_base_m = 0.005;      // Gaussian sigma at zero range
  double sigma_per_m2 = 0.001;      // plus this times depth^2 (stereo-like growth)
  double dropout_probability = 0.01;  // a valid pixel becomes no-hit
};

struct CameraConfig {
  CameraIntrinsics intrinsics;
  double max_range_m = 20.0;  // z-depth beyond this is "no hit"
  double pitch_deg = 0.0;     // extrinsic pitch on the body, nose-up positive
  Vec3 offset_body = Vec3::Zero();  // camera centre in the body frame (m)
  DepthNoise noise;

  void validate() const;
};

CameraConfig read_camera(const Config& config);

struct DepthImage {
  static constexpr float kNoHit = std::numeric_limits<float>::infinity();
  int width = 0;
  int height = 0;
  std::vector<float> depth;  // z-depth in m, row-major; kNoHit where no surface is within range

  float at(int u, int v) const { return depth[static_cast<size_t>(v) * width + u]; }
  static bool is_hit(float d) { return d < kNoHit; }
};

class DepthCamera {
 public:
  explicit DepthCamera(const CameraConfig& config = {});

  // The camera's rays for a vehicle pose (the body pose; extrinsics applied here).
  PinholeView view(const Pose& body_pose) const;
  DepthImage render(const World& world, const Pose& body_pose) const;
  // With the noise model when config.noise.enabled and rng is given.
  DepthImage render(const World& world, const Pose& body_pose, Rng* rng) const;
  void render_into(const World& world, const Pose& body_pose, DepthImage& out) const;

  const CameraConfig& config() const { return config_; }

 private:
  CameraConfig config_;
};

}  // namespace saga::world
