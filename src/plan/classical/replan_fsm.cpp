#include "saga/plan/classical/replan_fsm.hpp"

namespace saga::plan {

const char* to_string(ReplanState s) {
  switch (s) {
    case ReplanState::kNewTrajectory: return "new_trajectory";
    case ReplanState::kExecute: return "execute";
    case ReplanState::kReplan: return "replan";
    case ReplanState::kEmergency: return "emergency";
  }
  return "?";
}

ReplanState decide_replan(const ReplanRules& rules, const ReplanInputs& in) {
  if (!in.flying || !in.timed) return ReplanState::kNewTrajectory;
  if (!(in.tau_s < in.duration_s)) return ReplanState::kReplan;
  if (in.blocked_at_s)
    return *in.blocked_at_s - in.tau_s < rules.emergency_s ? ReplanState::kEmergency : ReplanState::kReplan;
  const bool far_from_goal = in.goal_distance_m > rules.no_replan_goal_m;
  const bool flown_enough = rules.replan_distance_m > 0 && in.flown_m > rules.replan_distance_m;
  const bool long_enough = rules.replan_interval_s > 0 && in.tau_s > rules.replan_interval_s;
  return far_from_goal && (flown_enough || long_enough) ? ReplanState::kReplan : ReplanState::kExecute;
}

}  // namespace saga::plan
