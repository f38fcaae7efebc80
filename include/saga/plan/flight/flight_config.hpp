#pragma once
// What a flight is flown at, the same on a vehicle (the ROS node) and in the simulator: the speed,
// the camera's and the controller's rates, where each plan starts and how the vehicle yaws. Its
// keys live in the configuration's `episode` section beside the simulator's own (the outcome
// checks, the vehicle's odometry, a push: saga/sim/episode.hpp), which the simulator reads on top.
#include <array>

#include "saga/core/config.hpp"
#include "saga/plan/flight/pilot.hpp"
#include "saga/plan/flight/yaw_policy.hpp"

namespace saga::plan {

// The flight speeds a flight may be asked for (m/s).
inline constexpr double kMinFlightSpeedMps = 0.5, kMaxFlightSpeedMps = 20.0;

struct FlightConfig {
  double max_speed_mps = 4.0;     // the flight's speed (in the benchmark the tested one)
  double camera_rate_hz = 30.0;   // a plan per depth frame
  double control_rate_hz = 50.0;  // command sampling
  StartPolicy start;              // keys plan_from, reanchor_position_m, reanchor_velocity_mps:
                                  // where each plan starts (saga/plan/flight/pilot.hpp)
  YawConfig yaw;                  // keys yaw_policy, yaw_rate_limit_rps, goal_yaw_weight,
                                  // max_yaw_from_velocity_deg, look_until_reached

  void validate() const;  // throws saga::Error naming the key (as episode.KEY) and its range
};

// The keys of section `episode` that FlightConfig reads.
inline constexpr std::array<const char*, 11> kFlightKeys = {
    "max_speed_mps",      "camera_rate_hz", "control_rate_hz", "plan_from",
    "reanchor_position_m", "reanchor_velocity_mps", "yaw_rate_limit_rps", "yaw_policy",
    "goal_yaw_weight",    "max_yaw_from_velocity_deg", "look_until_reached"};

// The flight's keys of section `episode`, validated. The section's other keys are the
// simulator's: a vehicle leaves them alone, sim::read_episode_config checks them (and refuses keys
// that neither knows).
FlightConfig read_flight_config(const Config& config);

}  // namespace saga::plan
