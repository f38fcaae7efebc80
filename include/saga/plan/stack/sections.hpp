#pragma once
// The configuration sections of the planners saga flies by name and of the layers under them,
// each read by its reader, so that a bad key or value is refused when a configuration loads.
#include "saga/core/config.hpp"

namespace saga::plan {

// lattice, limits and cost (core), map (mapping), model (the networks' architecture), and the
// planners' own: ego, fast, check, depth_filter, arrival, guide.
void check_planner_sections(const Config& config);

}  // namespace saga::plan
