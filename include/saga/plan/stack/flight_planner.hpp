#pragma once
// The one builder of a flight's planner stack (saga/plan/stack/flight_stack.hpp), for every name saga
// eval takes: what saga eval, saga demo and a vehicle node call.
#include <memory>
#include <string>

#include "saga/plan/planner.hpp"
#include "saga/plan/stack/flight_stack.hpp"

namespace saga::plan {

// The base planner of `spec` at `speed_mps` (0 = the training speed), from builtin_planners()
// (saga/plan/stack/planner_registry.hpp): a name nothing has is refused with the known names.
std::unique_ptr<Planner> make_base_planner(const PlannerSpec& spec, const FlightStackConfig& config, double speed_mps);

// make_base_planner, then wrap_flight_stack: the planner `name` (PlannerSpec's grammar) as it flies.
std::unique_ptr<Planner> make_flight_planner(const std::string& name, const FlightStackConfig& config, double speed_mps);

}  // namespace saga::plan
