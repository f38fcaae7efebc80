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
#include <limits>
#include <memory>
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
// default the whole trajectory); when none is, the first clear one of 21 "escapes" (quintics to
// rest `escape_m` beyond the brake's stopping distance, at yaw 0, +-15, +-30, +-40 deg by pitch 0,
// +-15 deg, nearest the base's choice in direction first; anchor kEscapeAnchor); when none of
// those is either, the brake (anchor kBrakeAnchor), asking to look `look_deg` towards the more
// open half of the frame (PlanResult::look_yaw_rad). Not part of the paper's method, which flies
// the lowest score as it is (Ego-planner, for one, stops when a collision is less than 1 s ahead,
// REFERENCE.md 2). The escapes and the brake keep the flight's limits.
struct CheckOptions {
  bool enabled = true;
  double clearance_m = 0.5;
  double blind_radius_m = 1.0;
  bool brake = true;  // false: when no candidate is clear, the base's own choice stands
  double escape_m = 2.0;  // the escapes end this far beyond the brake's stop (0 = no escapes)
  double reach_m = 0.0;  // > 0: a candidate need only be clear this far beyond the brake's stop (0 = all of it)
  double look_deg = 60.0;  // braking: the heading change asked for, towards the open side (0 = none)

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

 private:
  void choose(PlanResult& result, const PlanRequest& request) const;  // base's result: ok, candidates

  std::unique_ptr<Planner> base_;
  CheckOptions options_;
  world::CameraConfig camera_;
  MotionLimits limits_;
};

// `base` wrapped by section `check` when it is enabled or `force` is set, else `base` itself, for
// a flight at `speed_mps` (0 = the training speed of section `limits`; the brake's acceleration
// limit is that section's scaled to the speed).
std::unique_ptr<Planner> with_check(std::unique_ptr<Planner> base, const Config& config, double speed_mps,
                                    bool force = false);

}  // namespace saga::plan
