#include "saga/plan/stack/flight_planner.hpp"

#include <cmath>

#include "saga/core/error.hpp"
#include "saga/plan/stack/planner_registry.hpp"

namespace saga::plan {

std::unique_ptr<Planner> make_base_planner(const PlannerSpec& spec, const FlightStackConfig& c, double speed_mps) {
  if (speed_mps < 0 || !std::isfinite(speed_mps)) throw error("planner speed must be >= 0 m/s, got ", speed_mps);
  return builtin_planners().make(spec, c, speed_mps);
}

std::unique_ptr<Planner> make_flight_planner(const std::string& name, const FlightStackConfig& c, double speed_mps) {
  const PlannerSpec spec = PlannerSpec::parse(name);
  return wrap_flight_stack(make_base_planner(spec, c, speed_mps), spec.check, c, speed_mps, spec.guide);
}

}  // namespace saga::plan
