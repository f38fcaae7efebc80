#include "saga/plan/planner.hpp"

namespace saga::plan {

std::string to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::kOk: return "ok";
    case PlanStatus::kNoFeasibleCandidate: return "no_feasible_candidate";
  }
  return "?";
}

}  // namespace saga::plan
