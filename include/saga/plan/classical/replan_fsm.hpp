#pragma once
// When the classical planners plan (Ego-planner's replan rules, which both fly here;
// docs/benchmark.md lists where Fast-planner's own state machine differs): a pure decision on
// what is known at a depth frame, so that each rule has its test. The shell
// (saga/plan/classical/classical_planner.hpp) acts on it: a new trajectory or a replan is the
// planner's own search and optimisation, execute flies the rest of the current trajectory on,
// emergency brakes.
#include <optional>

#include "saga/plan/classical/options.hpp"

namespace saga::plan {

enum class ReplanState {
  kNewTrajectory,  // nothing is flown yet, or the frames carry no clock: plan
  kExecute,        // keep flying the current trajectory
  kReplan,         // it ran out, a collision lies ahead, or the rules' distance or time is up
  kEmergency,      // a collision less than emergency_s ahead: brake
};
const char* to_string(ReplanState s);  // "new_trajectory", "execute", "replan", "emergency"

// What the shell knows at a frame.
struct ReplanInputs {
  bool flying = false;        // a current trajectory exists
  bool timed = false;         // the frame has a clock (PlanRequest::time_s finite)
  double tau_s = 0.0;         // time on the current trajectory
  double duration_s = 0.0;    // its duration
  // The first time (on the trajectory's clock) at which its checked part, [tau, check_fraction
  // x duration], meets a blocked cell; only looked for while tau < duration.
  std::optional<double> blocked_at_s;
  double goal_distance_m = 0.0;  // from the vehicle to the goal
  double flown_m = 0.0;          // from where the current trajectory started to the vehicle
};

// In this order: no trajectory or no clock -> new trajectory; the trajectory ran out -> replan;
// a blocked point under emergency_s ahead -> emergency, farther -> replan; the goal farther than
// no_replan_goal_m and more than replan_distance_m flown (when > 0) or more than
// replan_interval_s on the trajectory (when > 0) -> replan; else execute.
ReplanState decide_replan(const ReplanRules& rules, const ReplanInputs& in);

}  // namespace saga::plan
