#include "saga/plan/planner.hpp"

#include <cmath>

#include "saga/core/error.hpp"

namespace saga::plan {

std::string to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::kOk: return "ok";
    case PlanStatus::kNoFeasibleCandidate: return "no_feasible_candidate";
  }
  return "?";
}

const char* anchor_kind(int anchor) {
  switch (anchor) {
    case kArrivalAnchor: return "arrival";
    case kBrakeAnchor: return "brake";
    case kEscapeAnchor: return "escape";
    case kKeepAnchor: return "keep";
    default: return "candidate";
  }
}

MotionLimits flight_limits(const Config& config, double speed_mps) {
  const MotionLimits trained = read_motion_limits(config);
  if (speed_mps < 0.0 || !std::isfinite(speed_mps)) throw error("planner speed must be >= 0 m/s, got ", speed_mps);
  return trained.scaled(speed_mps > 0.0 ? speed_mps / trained.max_speed_mps : 1.0);
}

}  // namespace saga::plan
