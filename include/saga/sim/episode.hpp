#pragma once
// The receding-horizon episode (docs/benchmark.md's protocol): the planning side is the
// vehicle's (saga/plan/flight/pilot.hpp: a plan per depth frame from the reference state, commands at
// the control rate, the yaw policy); the simulator adds the camera, the vehicle (ideal or
// SO3-tracked, saga/sim/vehicle.hpp) with its odometry, and the outcome checks. Ends on success,
// collision, timeout or leaving the map.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "saga/core/config.hpp"
#include "saga/plan/flight/flight_config.hpp"
#include "saga/plan/flight/pilot.hpp"
#include "saga/plan/flight/yaw_policy.hpp"
#include "saga/plan/planner.hpp"
#include "saga/sim/metrics.hpp"
#include "saga/sim/quadrotor.hpp"
#include "saga/sim/sensors.hpp"
#include "saga/sim/vehicle.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/geometric_world.hpp"

namespace saga::sim {

// kPlannerError: the planner failed (plan::PlanStatus::kPlannerError); the episode ends there.
enum class EpisodeOutcome { kSuccess, kCollision, kTimeout, kLeftMap, kPlannerError };
std::string to_string(EpisodeOutcome o);

// A simulated flight: the flight a vehicle flies (speed, rates, start and yaw policy:
// saga/plan/flight/flight_config.hpp) and what only the simulator has, the outcome checks, the
// vehicle's tracking and odometry, the camera's noise and a push.
struct EpisodeConfig : plan::FlightConfig {
  bool ideal_tracking = false;       // the vehicle follows the reference exactly
  double goal_radius_m = 1.5;
  double collision_distance_m = 0.25;
  double timeout_factor = 3.0;       // timeout = factor x nominal time + extra
  double timeout_extra_s = 10.0;
  double map_margin_m = 5.0;         // leaving the map's bounds by more than this ends the episode (the
                                     // pillars' surround band, world::PillarsConfig::surround_m, is wider)
  // Sensors, from section `sensors` (saga/sim/sensors.hpp), seeded by noise_seed: the odometry (what
  // plan_from measures) exact at sensors.vio.rate_hz, or with its vio part on sensors.vio's
  // visual-inertial errors (the controller flying on it where sensors.vio.feeds_controller); its
  // depth part turns camera.stereo on, its latency part delays the frames and the commands; and
  // depth_noise, the camera section's noise model on the depth frames.
  OdometryConfig odometry;
  bool depth_noise = false;
  bool stereo_depth = false;         // camera.stereo on every frame (the sensors' depth part)
  LatencyConfig latency;             // the sensors' latency part (off unless it is on)
  std::uint64_t noise_seed = 0;
  // A push (keys gust_at_s, gust_velocity_mps): at the first control tick from gust_at_s (< 0:
  // none) the vehicle's velocity changes by gust_velocity_mps (world), the SO3 vehicle only.
  double gust_at_s = -1.0;
  Vec3 gust_velocity_mps = Vec3::Zero();

  void validate() const;  // throws saga::Error naming the key (as episode.KEY) and its range
};

EpisodeConfig read_episode_config(const Config& config);

struct EpisodeResult {
  EpisodeOutcome outcome = EpisodeOutcome::kTimeout;
  double end_time_s = 0.0;
  int plans = 0;
  int failed_plans = 0;
  int measured_starts = 0;        // plans started from the odometry (plan_from odometry or reanchor)
  int dropped_frames = 0;         // frames that never reached the planner (the latency part)
  int stalls = 0;                 // plans that began an escape from a stall (PlanResult::stall)
  std::string error;              // the planner's message, for kPlannerError
  std::vector<TracePoint> trace;  // at the control rate
  FlightMetrics metrics;
};

// A successful plan as an observer sees it: when, the result, the frame it is in (world position
// of the body origin and R_wb) and the depth frame it was made on (as the planner got it).
struct PlanEvent {
  double time_s = 0.0;
  const plan::PlanResult& result;
  Vec3 origin = Vec3::Zero();
  Mat3 R_wb = Mat3::Identity();
  const world::DepthImage& depth;
};
// Called after every successful plan, e.g. to draw candidate fans or record a replay.
using PlanObserver = std::function<void(const PlanEvent&)>;

// The region a flight through `map` must keep to: the map's bounds grown by map_margin_m; a
// flight that leaves it ends as kLeftMap.
world::Aabb flight_region(const world::MapSpec& map, const EpisodeConfig& config);

EpisodeResult run_episode(const world::GeometricWorld& world, plan::Planner& planner, const EpisodeConfig& config,
                          const world::CameraConfig& camera = {}, const QuadrotorParams& vehicle = {},
                          const ControllerGains& gains = {}, const PlanObserver& observer = {});

}  // namespace saga::sim
