#pragma once
// The receding-horizon episode (DESIGN.md benchmark protocol): on every depth frame the planner
// plans from the reference state; the new trajectory replaces the current one; commands are
// sampled at the control rate and tracked by the SO3 controller (or followed exactly in the
// ideal mode). When a planner returns no usable trajectory the vehicle keeps the previous one and
// brakes when that runs out. Ends on success, collision, timeout or leaving the map.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "saga/core/config.hpp"
#include "saga/plan/planner.hpp"
#include "saga/sim/metrics.hpp"
#include "saga/sim/quadrotor.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/geometric_world.hpp"

namespace saga::sim {

enum class EpisodeOutcome { kSuccess, kCollision, kTimeout, kLeftMap };
std::string to_string(EpisodeOutcome o);

struct EpisodeConfig {
  double max_speed_mps = 4.0;        // the tested speed (nominal flight time = route / speed)
  double camera_rate_hz = 30.0;      // a plan per depth frame
  double control_rate_hz = 50.0;     // command sampling
  bool ideal_tracking = false;       // the vehicle follows the reference exactly
  bool plan_from_odometry = false;   // plan from the measured state instead of the reference
  double goal_radius_m = 1.5;
  double collision_distance_m = 0.25;
  double timeout_factor = 3.0;       // timeout = factor x nominal time + extra
  double timeout_extra_s = 10.0;
  double map_margin_m = 5.0;         // leaving the map's bounds by more than this ends the episode (the
                                     // pillars' surround band, world::PillarsConfig::surround_m, is wider)
  double yaw_rate_limit_rps = 0.5 * kPi;
  // The heading (yaw_heading_target below): "yopo" (YOPO's: along v_hat + w g_hat, w = 6 |dpsi| / pi)
  // or "blend" (velocity (1 - goal_yaw_weight) and goal (goal_yaw_weight) directions; before 2026-12-16).
  std::string yaw_policy = "yopo";
  double goal_yaw_weight = 0.5;      // the blend's goal share
  // ... and stays within this of the velocity's direction (deg; 180 = no limit), so that a
  // forward camera sees where the vehicle goes.
  double max_yaw_from_velocity_deg = 180.0;
  // A heading the planner asked to look towards is held until reached (true) or only until a
  // plan asks for nothing (false).
  bool look_until_reached = true;
  // Sensors: odometry at its own rate with optional Gaussian noise (used when planning from
  // odometry), and the camera's noise model on the depth frames; all seeded by noise_seed.
  double odometry_rate_hz = 100.0;
  double odometry_position_sigma_m = 0.0;
  double odometry_velocity_sigma_mps = 0.0;
  bool depth_noise = false;
  std::uint64_t noise_seed = 0;

  void validate() const;
};

EpisodeConfig read_episode_config(const Config& config);

// The heading the yaw turns towards (rate-limited by the caller), from the current yaw, the
// reference velocity and the vector to the goal, both world frame (only x, y are used); nullopt
// when neither gives a direction. "yopo": along v_hat + w g_hat with w = 6 |dpsi| / pi, dpsi the
// goal's bearing from the current yaw (v_hat = 0 below 0.1 m/s), so the heading turns harder
// towards a goal far off the axis. "blend": along (1 - goal_yaw_weight) v_hat + goal_yaw_weight g_hat.
std::optional<double> yaw_heading_target(const EpisodeConfig& config, double yaw, const Vec3& velocity,
                                         const Vec3& to_goal);

struct EpisodeResult {
  EpisodeOutcome outcome = EpisodeOutcome::kTimeout;
  double end_time_s = 0.0;
  int plans = 0;
  int failed_plans = 0;
  std::vector<TracePoint> trace;  // at the control rate
  FlightMetrics metrics;
};

// Called after every successful plan with the result and the frame it is in (world position of
// the body origin and R_wb), e.g. to draw candidate fans.
using PlanObserver = std::function<void(double t, const plan::PlanResult&, const Vec3& origin, const Mat3& R_wb)>;

EpisodeResult run_episode(const world::GeometricWorld& world, plan::Planner& planner, const EpisodeConfig& config,
                          const world::CameraConfig& camera = {}, const QuadrotorParams& vehicle = {},
                          const ControllerGains& gains = {}, const PlanObserver& observer = {});

}  // namespace saga::sim
