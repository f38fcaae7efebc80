#include "saga/sim/sections.hpp"

#include "saga/plan/flight/flight_config.hpp"
#include "saga/sim/episode.hpp"
#include "saga/sim/quadrotor.hpp"
#include "saga/sim/sensors.hpp"

namespace saga::sim {

void check_simulator_sections(const Config& c) {
  plan::read_flight_config(c);
  read_episode_config(c);
  read_quadrotor_params(c);
  read_controller_gains(c);
  read_sensors(c);
}

}  // namespace saga::sim
