#pragma once
// The simulator's front door: what a flight in simulation is flown with (the episode, the camera,
// the vehicle and its controller), read from a configuration in one place, and the flight itself.
// saga eval and saga demo, training's closed-loop flights, Python's FlightEnv and the ROS
// simulator node all build their flights from it.
#include "saga/core/config.hpp"
#include "saga/plan/planner.hpp"
#include "saga/sim/episode.hpp"
#include "saga/sim/quadrotor.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/geometric_world.hpp"

namespace saga::sim {

struct SimulatorConfig {
  EpisodeConfig episode;        // section episode: the flight's keys and the simulator's own
  world::CameraConfig camera;   // section camera
  QuadrotorParams vehicle;      // section quadrotor
  ControllerGains gains;        // section controller
};

// Sections episode, camera, quadrotor and controller of `config`, validated.
SimulatorConfig read_simulator_config(const Config& config);

class Simulator {
 public:
  Simulator() = default;  // the built-in defaults
  explicit Simulator(SimulatorConfig config) : config_(std::move(config)) {}
  explicit Simulator(const Config& config) : config_(read_simulator_config(config)) {}

  const SimulatorConfig& config() const { return config_; }
  // The episode's configuration at `speed_mps`, validated: a speed out of episode.max_speed_mps's
  // bounds (0 included) is refused by name.
  EpisodeConfig episode_at(double speed_mps) const;
  // One flight of `planner` through `world` at `speed_mps` (episode_at's), `observer` on its plans.
  EpisodeResult fly(const world::GeometricWorld& world, plan::Planner& planner, double speed_mps,
                    const PlanObserver& observer = {}) const;
  // The same with an episode configuration of the caller's (episode_at's, changed).
  EpisodeResult fly(const world::GeometricWorld& world, plan::Planner& planner, const EpisodeConfig& episode,
                    const PlanObserver& observer = {}) const;

 private:
  SimulatorConfig config_;
};

}  // namespace saga::sim
