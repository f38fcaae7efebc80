#include "saga/sim/simulator.hpp"

namespace saga::sim {

SimulatorConfig read_simulator_config(const Config& config) {
  SimulatorConfig c;
  c.episode = read_episode_config(config);
  c.camera = world::read_camera(config);
  c.vehicle = read_quadrotor_params(config);
  c.gains = read_controller_gains(config);
  return c;
}

EpisodeConfig Simulator::episode_at(double speed_mps) const {
  EpisodeConfig e = config_.episode;
  e.max_speed_mps = speed_mps;
  e.validate();
  return e;
}

EpisodeResult Simulator::fly(const world::GeometricWorld& world, plan::Planner& planner, double speed_mps,
                             const PlanObserver& observer) const {
  return fly(world, planner, episode_at(speed_mps), observer);
}

EpisodeResult Simulator::fly(const world::GeometricWorld& world, plan::Planner& planner, const EpisodeConfig& episode,
                             const PlanObserver& observer) const {
  return run_episode(world, planner, episode, config_.camera, config_.vehicle, config_.gains, observer);
}

}  // namespace saga::sim
