#pragma once
// What one depth frame says about a path, and what the last frames said about the space beside
// the vehicle: the part of the depth check (saga/plan/safety/depth_check.hpp) and of the arrival stop
// that answers "is this path clear, and if not, why".
//
// "Clear" uses only the frame it is given: every sample of the path (30 or more, at most 0.1 m
// apart) must be in view, in front of the surface its pixel sees, and at least `clearance_m`
// from every surface point the image contains. Samples within `blind_radius_m` of the vehicle
// are exempt: that space is mostly outside a forward camera's view now and was in view of the
// frames before (the near field holds it). One frame cannot see the far sides of obstacles nor
// what lies just outside the image, so a path it passes can come a little closer than
// `clearance_m` on the true map (tests/plan/test_arrival.cpp measures how much over seeded scenes).
#include <limits>
#include <vector>

#include "saga/core/quintic.hpp"
#include "saga/core/types.hpp"
#include "saga/world/camera.hpp"

namespace saga::plan {

// Why a path is not clear, or that it is.
enum class PathVerdict {
  kClear,
  kOutOfView,        // a sample behind the camera or outside the image
  kBehindSurface,    // a sample behind the surface its pixel sees: unknown space
  kInsideClearance,  // a sample within the clearance of a surface point of the frame
  kNearField,        // a sample near the vehicle within the clearance of a remembered point
};
const char* to_string(PathVerdict v);  // "clear", "out_of_view", "behind_surface", "inside_clearance", "near_field"

// One frame, prepared once (the depth range of every 8 x 8 tile) for any number of paths.
class DepthFrameCheck {
 public:
  // `camera`: the camera that took `depth` (intrinsics, extrinsic pitch and offset on the body).
  // Throws saga::Error when the image's size is not the camera's. Keeps a reference to `depth`.
  DepthFrameCheck(const world::DepthImage& depth, const world::CameraConfig& camera);

  // Whether a body-frame path (from the vehicle at t = 0) is clear by the rules above, and if not
  // the first reason found (the cheap tests on every sample come first); samples farther than
  // `reach_m` from its start need not be clear (the default: the whole path must be).
  PathVerdict check(const Quintic& body_path, double clearance_m, double blind_radius_m,
                    double reach_m = std::numeric_limits<double>::infinity()) const;

 private:
  static constexpr int kTile = 8;
  const world::DepthImage& depth_;
  world::PinholeView view_;
  int tiles_u_ = 0;
  std::vector<float> tile_lo_, tile_hi_;
};

// Surface points around the vehicle, in the body frame of a plan's start (the vehicle at the
// origin): what the frames of the last moments saw of the space a forward camera no longer shows.
// They hold a path's first metres, which the frame check exempts (its blind radius): without them
// a vehicle moving sideways or slowly replans before it ever leaves that radius, flies only the
// beginnings of its plans, and can creep into a pillar beside it that no frame shows any more.
class NearField {
 public:
  explicit NearField(std::vector<Vec3> points) : points_(std::move(points)) {}

  // Distance from `p` to the nearest point (infinity when there are none).
  double distance(const Vec3& p) const;
  // kClear when every sample of a body-frame path within `blind_radius_m` of its start (the
  // samples DepthFrameCheck::check exempts) stays at least min(`clearance_m`, d0 - kSlackM) from
  // every point, d0 being the start's own distance (a vehicle already closer than the clearance
  // may move along or away, never closer); else kNearField.
  PathVerdict check(const Quintic& body_path, double clearance_m, double blind_radius_m) const;

  static constexpr double kSlackM = 0.02;

 private:
  std::vector<Vec3> points_;
};

// A frame's surface points within `radius_m` of the body origin, in the body frame (`camera`:
// the camera that took it, as for DepthFrameCheck), from every `stride`-th pixel of every
// `stride`-th row, at most one per cube of `voxel_m` (the first in row-major pixel order).
std::vector<Vec3> surface_points(const world::DepthImage& depth, const world::CameraConfig& camera, double radius_m,
                                 double voxel_m, int stride = 1);

// Which half of a frame is more open: +1 left, -1 right (ties left). Each column's openness is
// its nearest hit in the rows within `band_px` of the image's middle row, capped at `range_m` (no
// hit: `range_m`); a half's is the mean over its columns.
int open_side(const world::DepthImage& depth, int band_px, double range_m);

// DepthFrameCheck(depth, camera).check(...): for a single path.
PathVerdict check_path_in_depth(const Quintic& body_path, const world::DepthImage& depth, const world::CameraConfig& camera,
                         double clearance_m, double blind_radius_m,
                         double reach_m = std::numeric_limits<double>::infinity());

}  // namespace saga::plan
