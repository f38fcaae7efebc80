#pragma once
// The configuration sections the simulator owns, each read by its reader, so that a bad key or
// value is refused when a configuration loads.
#include "saga/core/config.hpp"

namespace saga::sim {

// episode (the episode's and the flight's keys), quadrotor, controller and sensors.
void check_simulator_sections(const Config& config);

}  // namespace saga::sim
