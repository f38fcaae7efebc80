#include "saga/plan/safety/depth_frame.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "saga/core/error.hpp"

namespace saga::plan {

const char* to_string(PathVerdict v) {
  switch (v) {
    case PathVerdict::kClear: return "clear";
    case PathVerdict::kOutOfView: return "out_of_view";
    case PathVerdict::kBehindSurface: return "behind_surface";
    case PathVerdict::kInsideClearance: return "inside_clearance";
    case PathVerdict::kNearField: return "near_field";
  }
  return "?";
}

namespace {

// The checks' camera in the body frame, and the depth frame it must have taken.
world::PinholeView body_view(const world::DepthImage& depth, const world::CameraConfig& camera) {
  world::PinholeView view = world::DepthCamera(camera).view(Pose{});
  if (depth.width != view.width || depth.height != view.height ||
      depth.depth.size() != static_cast<size_t>(view.width) * view.height)
    throw error("depth image is ", depth.width, "x", depth.height, ", the camera makes ", view.width, "x",
                view.height);
  return view;
}

// The surface point pixel (iu, iv) sees at depth d, in the optical frame.
Vec3 optical_point(const world::PinholeView& view, int iu, int iv, float d) {
  return Vec3(d * (iu + 0.5 - view.cx) / view.fx, d * (iv + 0.5 - view.cy) / view.fy, d);
}

// How many samples a path is checked at: at most 0.1 m apart, 30 to 2000.
int sample_count(const Quintic& path) {
  return std::clamp(static_cast<int>(std::ceil(path.max_speed() * path.duration() / 0.1)), 30, 2000);
}

}  // namespace

DepthFrameCheck::DepthFrameCheck(const world::DepthImage& depth, const world::CameraConfig& camera)
    : depth_(depth), view_(body_view(depth, camera)) {
  // Depth range of the hits in each tile: a surface point q of depth d is at least |d - z| from a
  // sample of depth z, so a tile whose range misses [z - c, z + c] holds none within c.
  tiles_u_ = (view_.width + kTile - 1) / kTile;
  const int tiles_v = (view_.height + kTile - 1) / kTile;
  tile_lo_.assign(static_cast<size_t>(tiles_u_ * tiles_v), std::numeric_limits<float>::infinity());
  tile_hi_.assign(tile_lo_.size(), -std::numeric_limits<float>::infinity());
  for (int iv = 0; iv < view_.height; ++iv)
    for (int iu = 0; iu < view_.width; ++iu) {
      const float d = depth.at(iu, iv);
      if (!world::DepthImage::is_hit(d)) continue;
      const size_t t = static_cast<size_t>((iv / kTile) * tiles_u_ + iu / kTile);
      tile_lo_[t] = std::min(tile_lo_[t], d);
      tile_hi_[t] = std::max(tile_hi_[t], d);
    }
}

PathVerdict DepthFrameCheck::check(const Quintic& path, double clearance_m, double blind_radius_m, double reach_m) const {
  const world::PinholeView& view = view_;
  const Mat3 R_ob = view.R_wo.transpose();
  const double c2 = clearance_m * clearance_m;
  // Samples at most 0.1 m apart along the path, in the optical frame (x right, y down, z
  // forward); the cheap tests first, on every sample.
  const double T = path.duration();
  const int n = sample_count(path);
  const Vec3 start = path.position(0.0);
  std::vector<Vec3> samples;
  samples.reserve(static_cast<size_t>(n));
  for (int k = 1; k <= n; ++k) {
    const Vec3 p_body = path.position(T * k / n);
    const double from_start = (p_body - start).norm();
    if (from_start <= blind_radius_m || from_start > reach_m) continue;
    const Vec3 p = R_ob * (p_body - view.origin);
    if (!(p.z() > 0.0)) return PathVerdict::kOutOfView;  // behind the camera
    const double u = view.fx * p.x() / p.z() + view.cx, v = view.fy * p.y() / p.z() + view.cy;
    if (!(u >= 0 && v >= 0 && u < view.width && v < view.height)) return PathVerdict::kOutOfView;
    const float seen = depth_.at(static_cast<int>(u), static_cast<int>(v));
    if (world::DepthImage::is_hit(seen) && seen < p.z()) return PathVerdict::kBehindSurface;
    samples.push_back(p);
  }
  for (const Vec3& p : samples) {
    // The pixels that can see the clearance sphere, clipped to the image: those of the box around
    // it (a convex set projects inside its corners' projections; a box reaching behind the
    // camera is everything on the sphere's side of the image).
    double u_lo = 0, u_hi = view.width - 1, v_lo = 0, v_hi = view.height - 1;
    if (p.z() > clearance_m) {
      u_lo = v_lo = 1e300;
      u_hi = v_hi = -1e300;
      for (int corner = 0; corner < 8; ++corner) {
        const Vec3 b = p + clearance_m * Vec3(corner & 1 ? 1 : -1, corner & 2 ? 1 : -1, corner & 4 ? 1 : -1);
        const double bu = view.fx * b.x() / b.z() + view.cx, bv = view.fy * b.y() / b.z() + view.cy;
        u_lo = std::min(u_lo, bu), u_hi = std::max(u_hi, bu), v_lo = std::min(v_lo, bv), v_hi = std::max(v_hi, bv);
      }
    }
    const int u0 = std::max(0, static_cast<int>(std::floor(u_lo)));
    const int u1 = std::min(view.width - 1, static_cast<int>(std::floor(u_hi)));
    const int v0 = std::max(0, static_cast<int>(std::floor(v_lo)));
    const int v1 = std::min(view.height - 1, static_cast<int>(std::floor(v_hi)));
    const float z_lo = static_cast<float>(p.z() - clearance_m), z_hi = static_cast<float>(p.z() + clearance_m);
    for (int tv = v0 / kTile; tv <= v1 / kTile; ++tv)
      for (int tu = u0 / kTile; tu <= u1 / kTile; ++tu) {
        const size_t t = static_cast<size_t>(tv * tiles_u_ + tu);
        if (tile_lo_[t] > z_hi || tile_hi_[t] < z_lo) continue;
        for (int iv = std::max(v0, tv * kTile); iv <= std::min(v1, tv * kTile + kTile - 1); ++iv)
          for (int iu = std::max(u0, tu * kTile); iu <= std::min(u1, tu * kTile + kTile - 1); ++iu) {
            const float d = depth_.at(iu, iv);
            if (!(d >= z_lo && d <= z_hi)) continue;  // no hit, or too far in depth alone
            if ((optical_point(view, iu, iv, d) - p).squaredNorm() < c2) return PathVerdict::kInsideClearance;
          }
      }
  }
  return PathVerdict::kClear;
}

PathVerdict check_path_in_depth(const Quintic& path, const world::DepthImage& depth, const world::CameraConfig& camera,
                                double clearance_m, double blind_radius_m, double reach_m) {
  return DepthFrameCheck(depth, camera).check(path, clearance_m, blind_radius_m, reach_m);
}

double NearField::distance(const Vec3& p) const {
  double best = std::numeric_limits<double>::infinity();
  for (const Vec3& q : points_) best = std::min(best, (q - p).squaredNorm());
  return std::sqrt(best);
}

PathVerdict NearField::check(const Quintic& path, double clearance_m, double blind_radius_m) const {
  if (points_.empty() || !(blind_radius_m > 0)) return PathVerdict::kClear;
  const Vec3 start = path.position(0.0);
  const double need = std::min(clearance_m, distance(start) - kSlackM);
  if (!(need > 0)) return PathVerdict::kClear;
  const double need2 = need * need;
  // The samples of DepthFrameCheck::check, those it exempts.
  const double T = path.duration();
  const int n = sample_count(path);
  for (int k = 1; k <= n; ++k) {
    const Vec3 p = path.position(T * k / n);
    if ((p - start).norm() > blind_radius_m) continue;
    for (const Vec3& q : points_)
      if ((q - p).squaredNorm() < need2) return PathVerdict::kNearField;
  }
  return PathVerdict::kClear;
}

std::vector<Vec3> surface_points(const world::DepthImage& depth, const world::CameraConfig& camera, double radius_m,
                                 double voxel_m, int stride) {
  const world::PinholeView view = body_view(depth, camera);
  if (!(voxel_m > 0)) throw error("surface_points: the voxel size must be > 0, got ", voxel_m);
  if (stride < 1) throw error("surface_points: the pixel stride must be >= 1, got ", stride);
  // Voxel keys of 21 bits per axis, offset so that +-2^20 voxels stay positive; then the first
  // point of each voxel (a key's ties sorted by pixel order).
  std::vector<Vec3> all;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;  // (key, index into all)
  const double r2 = radius_m * radius_m;
  for (int iv = 0; iv < view.height; iv += stride)
    for (int iu = 0; iu < view.width; iu += stride) {
      const float d = depth.at(iu, iv);
      if (!world::DepthImage::is_hit(d)) continue;
      const Vec3 p = view.origin + view.R_wo * optical_point(view, iu, iv, d);
      if (p.squaredNorm() > r2) continue;
      std::uint64_t key = 0;
      for (int a = 0; a < 3; ++a)
        // The cell as a signed integer first: a negative double converted to uint64 is undefined
        // behaviour (found by UBSan; clang's code then merged other voxels' points).
        key = (key << 21) |
              (static_cast<std::uint64_t>(static_cast<std::int64_t>(std::clamp(std::floor(p[a] / voxel_m), -1e15, 1e15)) +
                                          (1 << 20)) &
               ((1u << 21) - 1));
      keyed.emplace_back(key, static_cast<std::uint32_t>(all.size()));
      all.push_back(p);
    }
  std::sort(keyed.begin(), keyed.end());
  std::vector<Vec3> points;
  for (size_t i = 0; i < keyed.size(); ++i)
    if (i == 0 || keyed[i].first != keyed[i - 1].first) points.push_back(all[keyed[i].second]);
  return points;
}

int open_side(const world::DepthImage& depth, int band_px, double range_m) {
  if (depth.width < 2 || depth.height < 1 || depth.depth.size() != static_cast<size_t>(depth.width) * depth.height)
    throw error("open_side: depth image is ", depth.width, "x", depth.height, " with ", depth.depth.size(), " pixels");
  const int mid = depth.height / 2;
  const int v0 = std::max(0, mid - band_px), v1 = std::min(depth.height - 1, mid + band_px);
  double left = 0, right = 0;
  const int half = depth.width / 2;
  for (int u = 0; u < depth.width; ++u) {
    double nearest = range_m;
    for (int v = v0; v <= v1; ++v) {
      const float d = depth.at(u, v);
      if (world::DepthImage::is_hit(d)) nearest = std::min(nearest, static_cast<double>(d));
    }
    if (u < half) left += nearest;
    else if (u >= depth.width - half) right += nearest;  // an odd width's middle column counts for neither
  }
  return left >= right ? 1 : -1;
}

}  // namespace saga::plan
