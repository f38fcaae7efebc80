#pragma once
// The one Planner interface for the learned planners and, later, the classical baselines, so that
// the benchmark treats them alike (OMPL's solve(), ruckig's Result).
#include <limits>
#include <string>
#include <vector>

#include "saga/core/config.hpp"
#include "saga/core/decode.hpp"
#include "saga/core/quintic.hpp"
#include "saga/core/trajectory.hpp"
#include "saga/core/types.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/world.hpp"

namespace saga::plan {

// kPlannerError: the planner itself failed (a network that output NaN or inf): not a scene
// without a way, and an episode that meets it ends with the outcome planner_error.
enum class PlanStatus { kOk, kNoFeasibleCandidate, kPlannerError };
std::string to_string(PlanStatus s);

struct PlanRequest {
  const world::DepthImage* depth = nullptr;  // the camera's latest frame
  Vec3 velocity_body = Vec3::Zero();         // m/s, body frame
  Vec3 accel_body = Vec3::Zero();            // m/s^2, body frame
  Vec3 goal_body = Vec3::UnitX();            // m, goal relative to the vehicle, body frame
  // Where the plan starts in the world (odometry on a vehicle): the networks ignore it, the depth
  // check's memory places the points of its last frames by it and R_wb.
  Vec3 position_world = Vec3::Zero();
  Mat3 R_wb = Mat3::Identity();
  // When the frame was taken (s, any steady clock; NaN: unknown). The depth check keeps flying
  // its last path by it (CheckOptions::keep_previous); the networks ignore it.
  double time_s = std::numeric_limits<double>::quiet_NaN();
  // Privileged: the simulator's world, for the expert planner only (null on a vehicle).
  const world::World* world = nullptr;
};

// Where a plan came from: one of the lattice's candidates (Candidate::anchor names which), or a
// manoeuvre of the wrappers every planner flies with: the arrival stop
// (saga/plan/arrival_planner.hpp), or the depth check's kept path, escapes and brake
// (saga/plan/depth_check.hpp).
// A classical planner's optimised B-spline is kSpline.
enum class PlanSource { kLattice, kArrival, kKeep, kEscape, kBrake, kSpline };
// "lattice", "arrival", "keep", "escape", "brake", "spline": what JSON, traces and tables print.
const char* to_string(PlanSource s);

struct Candidate {
  PlanSource source = PlanSource::kLattice;
  int anchor = 0;          // the lattice token (row-major) of a kLattice candidate; -1 for a manoeuvre
  State terminal_body;     // decoded terminal state
  double score = 0.0;      // predicted cost, lower is better (NaN for a manoeuvre)
  Trajectory trajectory;   // body frame, from the vehicle at t = 0 (a quintic but for the classical planners)
};

// A candidate that is no lattice token: a manoeuvre or a classical planner's trajectory, with
// its terminal state and no score (NaN).
Candidate manoeuvre(PlanSource source, const Trajectory& trajectory);

struct PlanResult {
  PlanStatus status = PlanStatus::kOk;
  std::string error;                 // what failed, for kPlannerError
  int chosen = -1;                   // index into candidates
  std::vector<Candidate> candidates; // every anchor's candidate
  double latency_ms = 0.0;           // the whole planning step
  // Parts of it, where a planner reports them (the classical planners: map fusion, search,
  // optimisation; 0 where there is no such part).
  struct Parts {
    double map_ms = 0.0, search_ms = 0.0, optimise_ms = 0.0;
  } parts;
  // A heading change the planner asks for (rad, body frame, left positive), or NaN for none: a
  // forward camera sees nothing beside the vehicle, so a planner with no way ahead can ask to
  // look elsewhere (the depth check does when it brakes). The vehicle's yaw owner decides.
  double look_yaw_rad = std::numeric_limits<double>::quiet_NaN();
  const Candidate& best() const { return candidates.at(static_cast<size_t>(chosen)); }
};

// A flight at another speed than the training speed (YOPO's time scaling, docs/reference.md): speeds x r,
// accelerations x r^2, durations / r, with r = speed / training speed. Computed once, by the
// builder (saga/plan/flight_stack.hpp), for every part of a planner stack.
struct SpeedScale {
  double ratio = 1.0;
  MotionLimits limits;  // the training limits scaled to the flight

  // `speed_mps` 0 = the training speed; throws saga::Error for a negative or non-finite speed.
  static SpeedScale of(const MotionLimits& trained, double speed_mps);
};

// Throws saga::Error naming what is wrong with a request: no depth image or one whose size is not
// `width` x `height`, a depth pixel that is NaN, -inf or negative, a non-finite velocity,
// acceleration, goal or pose, a goal at the vehicle. Every planner that reads a part of the
// request calls this one check.
void validate(const PlanRequest& request, int width, int height);

class Planner {
 public:
  virtual ~Planner() = default;
  // Throws saga::Error for invalid input (wrong image size, NaN/inf, goal at the vehicle);
  // expected outcomes come back in PlanResult::status.
  virtual PlanResult plan(const PlanRequest& request) = 0;
  virtual std::string name() const = 0;
  // Forget everything remembered from earlier requests: a new flight begins (a planner with no
  // memory has nothing to do; wrappers pass it on to their base).
  virtual void reset() {}
};

}  // namespace saga::plan
