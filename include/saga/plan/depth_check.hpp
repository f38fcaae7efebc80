#pragma once
// What one depth frame says about a path, and a planner that uses it to choose among another
// planner's candidates.
//
// "Clear" uses only the frame it is given: every sample of the path (30 or more, at most 0.1 m
// apart) must be in view, in front of the surface its pixel sees, and at least `clearance_m`
// from every surface point the image contains. Samples within `blind_radius_m` of the vehicle
// are exempt: that space is mostly outside a forward camera's view now and was in view of the
// frames before. One frame cannot see the far sides of obstacles nor what lies just outside the
// image, so a path it passes can come a little closer than `clearance_m` on the true map
// (tests/plan/test_arrival.cpp measures how much over seeded scenes).
#include <deque>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "saga/core/config.hpp"
#include "saga/core/decode.hpp"
#include "saga/core/quintic.hpp"
#include "saga/plan/planner.hpp"
#include "saga/world/camera.hpp"

namespace saga::plan {

// One frame, prepared once (the depth range of every 8 x 8 tile) for any number of paths.
class DepthFrameCheck {
 public:
  // `camera`: the camera that took `depth` (intrinsics, extrinsic pitch and offset on the body).
  // Throws saga::Error when the image's size is not the camera's. Keeps a reference to `depth`.
  DepthFrameCheck(const world::DepthImage& depth, const world::CameraConfig& camera);

  // Whether a body-frame path (from the vehicle at t = 0) is clear, by the rules above; samples
  // farther than `reach_m` from its start need not be (the default: the whole path must be).
  bool path_clear(const Quintic& body_path, double clearance_m, double blind_radius_m,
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
  // Whether every sample of a body-frame path within `blind_radius_m` of its start (the samples
  // of DepthFrameCheck::path_clear) stays at least min(`clearance_m`, d0 - kSlackM) from every
  // point, d0 being the start's own distance: a vehicle already closer than the clearance may
  // move along or away, never closer.
  bool path_clear(const Quintic& body_path, double clearance_m, double blind_radius_m) const;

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

// The same for a single path.
bool path_clear_in_depth(const Quintic& body_path, const world::DepthImage& depth, const world::CameraConfig& camera,
                         double clearance_m, double blind_radius_m,
                         double reach_m = std::numeric_limits<double>::infinity());

// The brake: a quintic from `start` (body frame) to rest straight ahead, decelerating at
// A = min(`max_accel_mps2`, |v0| / 0.25 s) from its first instant (the start's own acceleration
// is replaced), the shortest on a `step_s` grid that stays within A; its speed falls as a cubic,
// ending with zero acceleration.
Quintic brake_trajectory(const State& start, double max_accel_mps2, double step_s = 0.05);

// Section `check`: choose, among the base planner's candidates in order of their scores, the
// first the current frame shows clear (with `reach_m` > 0, only out to that far beyond the brake's
// stopping distance, so that the next frames can still stop it short of anything they find; by
// default the whole trajectory); when none is, and `keep_previous` is set, the rest of the path it
// chose last (a candidate or an escape), while the plan starts on it (within 0.1 m and 0.25 m/s),
// its end is at least as far away as an escape's (escape_m beyond the brake's stop, so that a
// brake begun when it is given up stops within what was checked) and it is clear by the same
// rules (anchor kKeepAnchor; the request needs time_s): the "keeps the previous one",
// without which a vehicle at rest beside a pillar can lose every path it finds to a brake on the
// next frame and never set off; else the first clear one of 21 "escapes" (quintics to rest
// `escape_m` beyond the brake's stopping distance, at yaw 0, +-15, +-30, +-40 deg by pitch 0,
// +-15 deg, nearest the base's choice in direction first; anchor kEscapeAnchor); when none of
// those is either, the brake (anchor kBrakeAnchor), asking to look `look_deg` towards the more
// open half of the frame (PlanResult::look_yaw_rad; with `keep_turning`, brake after brake, the
// way the first of them chose, until a path is flown again). With `memory_frames` > 0 every path
// and escape must also keep clear of the surface points (within 6 m of the camera) of the frames
// of the last `memory_frames` plans, the current one included, in its first `blind_radius_m`
// (NearField; placed in the world by the requests' position_world and R_wb, so a vehicle needs
// odometry; Planner::reset forgets them and the turn). Not part of the paper's method, which flies
// the lowest score as it is (Ego-planner, for one, stops when a collision is less than 1 s ahead,
// REFERENCE.md 2). The escapes and the brake keep the flight's limits.
struct CheckOptions {
  // Off by default since 2026-12-16: a plain planner name flies the paper's selection (the lowest
  // predicted score as it is); NAME+check in saga eval, and saga demo --check, fly through this.
  bool enabled = false;
  double clearance_m = 0.5;
  double blind_radius_m = 1.0;
  bool brake = true;  // false: when no candidate is clear, the base's own choice stands
  double escape_m = 2.0;  // the escapes end this far beyond the brake's stop (0 = no escapes)
  double reach_m = 0.0;  // > 0: a candidate need only be clear this far beyond the brake's stop (0 = all of it)
  double look_deg = 60.0;  // braking: the heading change asked for, towards the open side (0 = none)
  int memory_frames = 30;  // frames whose points hold a path's first blind_radius_m (0 = none: exempt)
  // Braking frame after braking frame, keep turning the way the first one chose (true), or look
  // towards each frame's more open half (false).
  bool keep_turning = true;
  bool keep_previous = false;  // no candidate clear: fly on along the last path while it is clear

  void validate() const;  // throws saga::Error naming the bad field
};

CheckOptions read_check_options(const Config& config);

class CheckedPlanner : public Planner {
 public:
  // `flight_limits`: the flight's speed and acceleration limits, for the brake and the escapes.
  CheckedPlanner(std::unique_ptr<Planner> base, const CheckOptions& options, const world::CameraConfig& camera,
                 const MotionLimits& flight_limits);
  PlanResult plan(const PlanRequest& request) override;
  std::string name() const override { return base_->name() + "+check"; }
  void reset() override;

  // Surface points a frame leaves in the memory: those this near the camera, from every second
  // pixel of every second row (0.04 m apart at 1.5 m), one per voxel.
  static constexpr double kMemoryRadiusM = 6.0, kMemoryVoxelM = 0.1;
  static constexpr int kMemoryStride = 2;

 private:
  // base's result: ok, candidates; `near`: the memory's points near the vehicle (null: none)
  void choose(PlanResult& result, const PlanRequest& request, const NearField* near);
  NearField near_field(const PlanRequest& request) const;  // the memory and this frame, body frame
  void remember(const PlanRequest& request);  // this frame's points, in the world


  std::unique_ptr<Planner> base_;
  CheckOptions options_;
  world::CameraConfig camera_;
  MotionLimits limits_;
  std::deque<std::vector<Vec3>> memory_;  // world points of the last frames, oldest first
  int turning_ = 0;  // keep_turning: the way the brakes since the last flown path looked (+1 left, -1 right, 0 none)
  // keep_previous: the last candidate or escape chosen, in the world (as the vehicle flies it).
  struct Flown {
    Quintic body;
    Mat3 R_wb;
    Vec3 origin;
    double t0;
  };
  std::optional<Flown> previous_;
  // The rest of previous_ from this request on, in its body frame, when the plan starts on it and
  // the rest ends at least `min_length_m` from here.
  std::optional<Quintic> previous_rest(const PlanRequest& request, double min_length_m) const;
};

// `base` wrapped by section `check` when it is enabled or `force` is set, else `base` itself, for
// a flight at `speed_mps` (0 = the training speed of section `limits`; the brake's acceleration
// limit is that section's scaled to the speed).
std::unique_ptr<Planner> with_check(std::unique_ptr<Planner> base, const Config& config, double speed_mps,
                                    bool force = false);

}  // namespace saga::plan
