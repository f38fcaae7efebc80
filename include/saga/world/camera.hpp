#pragma once
// Pinhole depth camera: occlusion-correct z-depth from any vehicle attitude, an extrinsic pitch
// on the body, a maximum range, and optional seeded error models: Gaussian noise, or a stereo
// pair's errors.
#include <limits>
#include <string>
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

// An active stereo camera's errors (saga/world/stereo_depth.hpp), applied when enabled.
struct StereoDepthConfig {
  bool enabled = false;
  double baseline_m = 0.05;               // the second imager sits this far along the optical +x (right)
  double subpixel_px = 0.08;              // disparity error (sigma_z = z^2 s / (f B), f = fx)
  double min_range_m = 0.2;               // nearer: no depth
  double cutoff_m = 10.0;                 // farther: no depth
  double dropout_start_m = 4.0;           // from here the chance of a hole grows linearly,
  double dropout_full_m = 8.0;            // reaching dropout_probability here (and kept to the cutoff)
  double dropout_probability = 0.2;
  double grazing_limit_deg = 75.0;        // surfaces seen more obliquely than this: no depth
  double hole_probability = 0.01;         // a pixel without texture: no depth
  double false_near_probability = 0.003;  // a pixel reads U(min_range_m, z) instead of z
  double quantum_m = 0.001;               // the depth unit (0: none)
  bool shadow = true;                     // the band seen by one imager only: no depth

  // Throws saga::Error naming `prefix`KEY and its range.
  void validate(const std::string& prefix = "camera.stereo.") const;
};

struct CameraConfig {
  CameraIntrinsics intrinsics;
  double max_range_m = 20.0;  // z-depth beyond this is "no hit"
  double pitch_deg = 0.0;     // extrinsic pitch on the body, nose-up positive
  Vec3 offset_body = Vec3::Zero();  // camera centre in the body frame (m)
  DepthNoise noise;
  StereoDepthConfig stereo;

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
  // With the noise model (config.noise) and the stereo errors (config.stereo) that are enabled,
  // when rng is given.
  DepthImage render(const World& world, const Pose& body_pose, Rng* rng) const;
  void render_into(const World& world, const Pose& body_pose, DepthImage& out) const;

  const CameraConfig& config() const { return config_; }

 private:
  CameraConfig config_;
};

}  // namespace saga::world
