#include "saga/world/stereo_depth.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "saga/core/error.hpp"
#include "saga/core/types.hpp"

namespace saga::world {

namespace {

// Neighbours whose depths differ by more than this fraction are on two surfaces (an edge), not one.
constexpr double kSameSurface = 0.3;

// The camera's constants, computed once an image (fx() takes a tangent).
struct Pinhole {
  double fx, cx, cy;
  explicit Pinhole(const CameraIntrinsics& k) : fx(k.fx()), cx(k.cx()), cy(k.cy()) {}
  Vec3 back_project(int u, int v, double z) const { return z * Vec3((u + 0.5 - cx) / fx, (v + 0.5 - cy) / fx, 1.0); }
};

}  // namespace

void StereoDepthConfig::validate(const std::string& prefix) const {
  require_in_range(prefix, "baseline_m", baseline_m, 1e-3, 1.0, " m");
  require_in_range(prefix, "subpixel_px", subpixel_px, 0.0, 10.0, " px");
  require_in_range(prefix, "min_range_m", min_range_m, 0.0, 10.0, " m");
  require_in_range(prefix, "cutoff_m", cutoff_m, 0.1, 1000.0, " m");
  require_in_range(prefix, "dropout_start_m", dropout_start_m, 0.0, 1000.0, " m");
  require_in_range(prefix, "dropout_full_m", dropout_full_m, 0.0, 1000.0, " m");
  require_in_range(prefix, "dropout_probability", dropout_probability, 0.0, 1.0);
  require_in_range(prefix, "grazing_limit_deg", grazing_limit_deg, 0.0, 90.0, " deg");
  require_in_range(prefix, "hole_probability", hole_probability, 0.0, 1.0);
  require_in_range(prefix, "false_near_probability", false_near_probability, 0.0, 1.0);
  require_in_range(prefix, "quantum_m", quantum_m, 0.0, 1.0, " m");
  if (!(min_range_m < cutoff_m)) throw error(prefix, "min_range_m (", min_range_m, ") must be below cutoff_m (", cutoff_m, ")");
  if (!(dropout_start_m < dropout_full_m))
    throw error(prefix, "dropout_start_m (", dropout_start_m, ") must be below dropout_full_m (", dropout_full_m, ")");
}

double stereo_depth_sigma(const StereoDepthConfig& c, double fx, double z) { return z * z * c.subpixel_px / (fx * c.baseline_m); }

std::vector<bool> stereo_shadow(const DepthImage& img, double fx, double baseline_m) {
  std::vector<bool> shadow(img.depth.size(), false);
  const double fb = fx * baseline_m;
  for (int v = 0; v < img.height; ++v) {
    // The leftmost column the second imager sees any pixel to the right of u at.
    double leftmost = std::numeric_limits<double>::infinity();
    for (int u = img.width - 1; u >= 0; --u) {
      const float z = img.at(u, v);
      if (!DepthImage::is_hit(z) || !(z > 0)) continue;
      const double column = u - fb / z;
      if (leftmost < column) shadow[static_cast<size_t>(v) * img.width + u] = true;
      leftmost = std::min(leftmost, column);
    }
  }
  return shadow;
}

std::vector<bool> grazing_pixels(const DepthImage& img, const CameraIntrinsics& k, double limit_deg) {
  std::vector<bool> grazing(img.depth.size(), false);
  const double cos_limit = std::cos(deg2rad(limit_deg));
  const Pinhole pin(k);
  const auto same_surface = [&img](int u, int v, double z) {
    if (u < 0 || v < 0 || u >= img.width || v >= img.height) return false;
    const float n = img.at(u, v);
    return DepthImage::is_hit(n) && std::abs(n - z) <= kSameSurface * z;
  };
  for (int v = 0; v < img.height; ++v)
    for (int u = 0; u < img.width; ++u) {
      const float z = img.at(u, v);
      if (!DepthImage::is_hit(z) || !(z > 0)) continue;
      if (!same_surface(u - 1, v, z) || !same_surface(u + 1, v, z) || !same_surface(u, v - 1, z) ||
          !same_surface(u, v + 1, z))
        continue;
      const Vec3 du = pin.back_project(u + 1, v, img.at(u + 1, v)) - pin.back_project(u - 1, v, img.at(u - 1, v));
      const Vec3 dv = pin.back_project(u, v + 1, img.at(u, v + 1)) - pin.back_project(u, v - 1, img.at(u, v - 1));
      const Vec3 normal = du.cross(dv), ray = pin.back_project(u, v, z);
      const double denom = normal.norm() * ray.norm();
      if (denom > 0 && std::abs(normal.dot(ray)) < cos_limit * denom) grazing[static_cast<size_t>(v) * img.width + u] = true;
    }
  return grazing;
}

void apply_stereo_errors(const StereoDepthConfig& c, const CameraIntrinsics& k, DepthImage& img, Rng& rng) {
  c.validate();
  k.validate();
  if (img.width != k.width || img.height != k.height || img.depth.size() != static_cast<size_t>(k.width) * k.height)
    throw error("stereo depth: the image is ", img.width, " x ", img.height, ", the camera's ", k.width, " x ", k.height);
  const double fx = k.fx();
  const std::vector<bool> shadow = c.shadow ? stereo_shadow(img, fx, c.baseline_m) : std::vector<bool>();
  const std::vector<bool> grazing = grazing_pixels(img, k, c.grazing_limit_deg);
  for (size_t i = 0; i < img.depth.size(); ++i) {
    float& d = img.depth[i];
    if (!DepthImage::is_hit(d)) continue;
    const double z = d;
    if ((c.shadow && shadow[i]) || grazing[i] || z < c.min_range_m || z > c.cutoff_m) {
      d = DepthImage::kNoHit;
      continue;
    }
    // Every pixel draws the same numbers in the same order, so that one change keeps the rest.
    const double noise = rng.normal(0.0, 1.0), u_drop = rng.uniform(), u_hole = rng.uniform(), u_near = rng.uniform(),
                 u_depth = rng.uniform();
    const double ramp = std::clamp((z - c.dropout_start_m) / (c.dropout_full_m - c.dropout_start_m), 0.0, 1.0);
    if (u_drop < ramp * c.dropout_probability || u_hole < c.hole_probability) {
      d = DepthImage::kNoHit;
      continue;
    }
    double measured = u_near < c.false_near_probability ? c.min_range_m + u_depth * (z - c.min_range_m)
                                                         : z + noise * stereo_depth_sigma(c, fx, z);
    if (c.quantum_m > 0) measured = std::round(measured / c.quantum_m) * c.quantum_m;
    d = (measured >= c.min_range_m && measured <= c.cutoff_m) ? static_cast<float>(measured) : DepthImage::kNoHit;
  }
}

}  // namespace saga::world
