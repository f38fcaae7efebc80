#pragma once
// The depth check: a planner that chooses among another planner's candidates by what the depth
// frames show, and falls back on manoeuvres of its own when none is clear. Not part of the
// paper's method, which flies the lowest score as it is (Ego-planner, for one, stops when a
// collision is less than 1 s ahead, Zhou et al. 2021); docs/depth-check.md gives the design.
//
// Its three jobs live in three files: what is clear (saga/plan/safety/depth_frame.hpp: the frame test
// and the near field), how to move when nothing is (saga/plan/manoeuvres.hpp: brake, escapes,
// stops), and the fallback policy below, a state machine with one state per kind of plan.
//
// The policy, on every frame: the base planner's candidates in order of their scores, the first
// the current frame shows clear (with `reach_m` > 0, only out to that far beyond the brake's
// stopping distance, so that the next frames can still stop it short of anything they find; by
// default the whole trajectory): kLattice. When none is and `keep_previous` is set, the rest of
// the path chosen last (a candidate or an escape), while the plan starts on it (within 0.1 m and
// 0.25 m/s), its end is at least as far away as an escape's and it is clear by the same rules
// (the request needs time_s): kKeep. Else the first clear escape (a stop `escape_m` beyond the
// brake's stopping distance, directions nearest the base's choice first): kEscape. Else the brake,
// asking to look `look_deg` towards the more open half of the frame (with `keep_turning`, brake
// after brake the way the first of them chose): kBrake. With `memory_frames` > 0 every path must
// also keep clear, in its first `blind_radius_m`, of the surface points (within 6 m of the
// camera) of the last `memory_frames` frames (placed in the world by the requests' position_world
// and R_wb, so a vehicle needs odometry). Planner::reset returns to kIdle and forgets them. The
// escapes and the brake keep the flight's limits.
#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include "saga/core/config.hpp"
#include "saga/core/decode.hpp"
#include "saga/core/quintic.hpp"
#include "saga/plan/manoeuvres.hpp"
#include "saga/plan/planner.hpp"
#include "saga/plan/safety/depth_frame.hpp"
#include "saga/world/camera.hpp"

namespace saga::plan {

struct CheckOptions {
  // Off by default: a plain planner name flies the paper's selection (the lowest
  // predicted score as it is); NAME+check in saga eval, and saga demo --check, fly through this.
  bool enabled = false;
  double clearance_m = 0.5;     // from every surface point a frame shows
  double blind_radius_m = 1.0;  // path samples this near the vehicle need not be in view (the near field holds them)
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

CheckOptions read_check_options(const Config& config);  // section `check`, validated

// The fallback policy's states: what the last frame chose.
enum class CheckState {
  kIdle,        // no frame since the start or the last reset
  kLattice,     // a base candidate the frame shows clear
  kKeep,        // none was: flying on along the path chosen before
  kEscape,      // none was, nor the last path: an escape
  kBrake,       // nothing was: braking, looking aside
  kBaseChoice,  // nothing was and `brake` is off: the base's own choice stands
};
const char* to_string(CheckState s);  // "idle", "lattice", "keep", "escape", "brake", "base_choice"

class CheckedPlanner : public Planner {
 public:
  // `flight_limits`: the flight's speed and acceleration limits, for the brake and the escapes.
  CheckedPlanner(std::unique_ptr<Planner> base, const CheckOptions& options, const world::CameraConfig& camera,
                 const MotionLimits& flight_limits);
  PlanResult plan(const PlanRequest& request) override;
  std::string name() const override { return base_->name() + "+check"; }
  void reset() override;

  CheckState state() const { return state_; }
  // Why the base's own choice was passed over on the last frame (kClear when it was flown).
  PathVerdict base_choice_verdict() const { return base_verdict_; }

  // Surface points a frame leaves in the memory: those this near the camera, from every second
  // pixel of every second row (0.04 m apart at 1.5 m), one per voxel.
  static constexpr double kMemoryRadiusM = 6.0, kMemoryVoxelM = 0.1;
  static constexpr int kMemoryStride = 2;

 private:
  // A path chosen earlier, in the world, as the vehicle flies it.
  struct Flown {
    Quintic body;  // body frame of the plan that chose it
    Mat3 R_wb;     // that plan's attitude
    Vec3 origin;   // and position, world
    double t0;     // and time
  };

  // The policy on one frame: `result` is the base's (ok, with candidates); `near`: the memory's
  // points near the vehicle (null: none). Sets state_ and result.chosen (appending a manoeuvre).
  void choose(PlanResult& result, const PlanRequest& request, const NearField* near);
  NearField near_field(const PlanRequest& request) const;  // the memory and this frame, body frame
  void remember(const PlanRequest& request);                // this frame's points, in the world
  // The rest of previous_ from this request on, in its body frame, when the plan starts on it and
  // the rest ends at least `min_length_m` from here.
  std::optional<Quintic> previous_rest(const PlanRequest& request, double min_length_m) const;

  std::unique_ptr<Planner> base_;  // whose candidates are checked
  CheckOptions options_;           // section `check`
  world::CameraConfig camera_;     // that took the frames
  MotionLimits limits_;            // the flight's, for the brake and the escapes
  CheckState state_ = CheckState::kIdle;           // what the last frame chose
  PathVerdict base_verdict_ = PathVerdict::kClear;  // why the base's choice was not flown
  int turning_ = 0;                     // kBrake with keep_turning: the way the brakes look (+1 left, -1 right)
  std::deque<std::vector<Vec3>> memory_;  // world points of the last frames, oldest first
  std::optional<Flown> previous_;        // keep_previous: the last candidate or escape chosen
};

}  // namespace saga::plan
