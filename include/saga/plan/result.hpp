#pragma once
// What a planner answers: its status, its candidates and the chosen one, its latency.
#include <limits>
#include <string>
#include <vector>

#include "saga/core/decode.hpp"
#include "saga/core/trajectory.hpp"
#include "saga/core/types.hpp"

namespace saga::plan {

// kPlannerError: the planner itself failed (a network that output NaN or inf): not a scene
// without a way, and an episode that meets it ends with the outcome planner_error.
enum class PlanStatus { kOk, kNoFeasibleCandidate, kPlannerError };
std::string to_string(PlanStatus s);

// Where a plan came from: one of the lattice's candidates (Candidate::anchor names which), or a
// manoeuvre of the wrappers every planner flies with: the arrival stop
// (saga/plan/safety/arrival_planner.hpp), or the depth check's kept path, escapes and brake
// (saga/plan/safety/depth_check.hpp).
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
  // The goal the plan steered towards when a wrapper replaced the request's (the guide's point
  // ahead on its route, saga/plan/guide/guided_planner.hpp), body frame of the request; NaN when
  // it steered towards the request's own goal. The heading faces it (saga/plan/flight/pilot.hpp).
  Vec3 steer_goal_body = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  // This plan began an escape from a stall (the guide found no progress along its route).
  bool stall = false;
  const Candidate& best() const { return candidates.at(static_cast<size_t>(chosen)); }
};

}  // namespace saga::plan
