#include "saga/sim/episode.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/core/random.hpp"
#include "saga/plan/flight/pilot.hpp"
#include "saga/sim/vehicle.hpp"

namespace saga::sim {

std::string to_string(EpisodeOutcome o) {
  switch (o) {
    case EpisodeOutcome::kSuccess: return "success";
    case EpisodeOutcome::kCollision: return "collision";
    case EpisodeOutcome::kTimeout: return "timeout";
    case EpisodeOutcome::kLeftMap: return "left_map";
    case EpisodeOutcome::kPlannerError: return "planner_error";
  }
  return "?";
}

void EpisodeConfig::validate() const {
  // Each value within what a flight of this simulator can mean; a speed of 0.01 m/s would
  // simulate hours with no progress, a rate of 1e9 Hz would never end a second.
  const auto in = [](const char* key, double v, double lo, double hi, const char* unit) {
    if (!(v >= lo && v <= hi))
      throw error("episode.", key, ": ", v, " is out of range [", lo, ", ", hi, "]", unit);
  };
  FlightConfig::validate();
  in("goal_radius_m", goal_radius_m, 0.01, 100.0, " m");
  in("collision_distance_m", collision_distance_m, 0.0, 10.0, " m");
  in("timeout_factor", timeout_factor, 0.01, 100.0, "");
  in("timeout_extra_s", timeout_extra_s, 0.0, 3600.0, " s");
  in("map_margin_m", map_margin_m, 0.0, 1000.0, " m");
  odometry.validate("sensors.vio.");
  latency.validate();
  in("gust_at_s", gust_at_s, -1e9, 1e6, " s (< 0: none)");
  if (!gust_velocity_mps.allFinite() || gust_velocity_mps.norm() > 50.0)
    throw error("episode.gust_velocity_mps: (", gust_velocity_mps.transpose(), ") must be finite and at most 50 m/s");
  if (gust_at_s >= 0 && ideal_tracking)
    throw error("episode.gust_at_s: the ideal vehicle (episode.ideal_tracking) follows its reference exactly and "
                "cannot be pushed");
}

EpisodeConfig read_episode_config(const Config& config) {
  EpisodeConfig c;
  static_cast<plan::FlightConfig&>(c) = plan::read_flight_config(config);
  std::vector<double> gust{0.0, 0.0, 0.0};
  const YAML::Node episode = config.section("episode");
  // The odometry's errors are one section's, sensors.vio (an earlier episode.odometry_* key is
  // refused with where it went, not taken beside it).
  if (episode.IsMap())
    for (const auto& kv : episode) {
      const std::string key = kv.first.as<std::string>("");
      if (key.rfind("odometry_", 0) == 0)
        throw error(config.source(), ": episode.", key, " is now sensors.vio.",
                    key == "odometry_feeds_controller" ? std::string("feeds_controller") : key.substr(9),
                    " (the odometry's model, used where sensors.odometry is on; off, the odometry is exact at "
                    "sensors.vio.rate_hz)");
    }
  SectionReader reader(episode, config.source() + ": episode");
  for (const char* key : plan::kFlightKeys) reader.claim(key);
  reader.field("ideal_tracking", c.ideal_tracking)
      .field("goal_radius_m", c.goal_radius_m)
      .field("collision_distance_m", c.collision_distance_m)
      .field("timeout_factor", c.timeout_factor)
      .field("timeout_extra_s", c.timeout_extra_s)
      .field("map_margin_m", c.map_margin_m)
      .field("gust_at_s", c.gust_at_s)
      .field("gust_velocity_mps", gust)
      .field("depth_noise", c.depth_noise)
      .field("noise_seed", c.noise_seed)
      .finish();
  if (gust.size() != 3)
    throw error(config.source(), ": episode.gust_velocity_mps must have 3 values (x, y, z in m/s), got ", gust.size());
  c.gust_velocity_mps = Vec3(gust[0], gust[1], gust[2]);
  const SensorsConfig sensors = read_sensors(config);
  // The odometry: the vio part's model where it is on; off, exact samples at its rate.
  c.odometry = OdometryConfig{};
  c.odometry.rate_hz = sensors.vio.rate_hz;
  if (sensors.odometry) c.odometry = sensors.vio;
  c.stereo_depth = sensors.depth;
  c.latency = sensors.delays;
  c.validate();
  return c;
}

world::Aabb flight_region(const world::MapSpec& map, const EpisodeConfig& config) {
  return map.bounds.expanded(config.map_margin_m);
}

namespace {

// The outcome at a control tick, if the flight ends there (collisions are the vehicle's).
std::optional<EpisodeOutcome> outcome_at(const Vec3& p, double t, const Vec3& goal, double goal_radius_m,
                                         const world::Aabb& region, double timeout_s) {
  if ((p - goal).norm() <= goal_radius_m) return EpisodeOutcome::kSuccess;
  if (!region.contains(p)) return EpisodeOutcome::kLeftMap;
  if (t >= timeout_s) return EpisodeOutcome::kTimeout;
  return std::nullopt;
}

}  // namespace

EpisodeResult run_episode(const world::GeometricWorld& world, plan::Planner& planner, const EpisodeConfig& cfg,
                          const world::CameraConfig& camera_cfg, const QuadrotorParams& vehicle_params,
                          const ControllerGains& gains, const PlanObserver& observer) {
  cfg.validate();
  const world::MapSpec& map = world.spec();
  world::CameraConfig cam_cfg = camera_cfg;
  if (cfg.depth_noise) cam_cfg.noise.enabled = true;
  if (cfg.stereo_depth) cam_cfg.stereo.enabled = true;
  const world::DepthCamera camera(cam_cfg);
  Rng depth_rng(derive_seed(cfg.noise_seed, 1));
  FrameQueue frames(cfg.latency, derive_seed(cfg.noise_seed, 3));
  const double command_delay = cfg.latency.enabled ? cfg.latency.command_delay_s : 0.0;
  const bool sensed_depth = cam_cfg.noise.enabled || cam_cfg.stereo.enabled;  // else the exact image
  const Vec3 route = map.goal - map.start;
  const double yaw0 = std::atan2(route.y(), route.x());
  SimulatedVehicle vehicle(cfg.ideal_tracking, vehicle_params, gains, cfg.odometry, derive_seed(cfg.noise_seed, 2),
                           map.start, yaw0);
  plan::Pilot pilot(planner, cfg.yaw, map.start, yaw0);
  plan::ReplanClock clock(cfg.camera_rate_hz);
  const double dt = 1.0 / cfg.control_rate_hz;
  const double timeout = cfg.timeout_factor * route.norm() / cfg.max_speed_mps + cfg.timeout_extra_s;
  const world::Aabb region = flight_region(map, cfg);
  const auto reference = [&pilot](double t) { return pilot.reference(t); };

  EpisodeResult result;
  result.outcome = EpisodeOutcome::kTimeout;
  bool pushed = false;
  for (int k = 0;; ++k) {
    const double t = k * dt;
    const Vec3 p_true = vehicle.position();
    const Mat3 R_true = vehicle.attitude();
    TracePoint tp;
    tp.t = t;
    tp.position = p_true;
    tp.velocity = vehicle.velocity();

    // A depth frame, exposed now at the true pose. Without latency it is planned on at once; with
    // it, it reaches the planner later (or never) and is planned on then.
    if (clock.due(t) &&
        !frames.expose(t, camera.render(world, pose_of(p_true, R_true), sensed_depth ? &depth_rng : nullptr)))
      ++result.dropped_frames;
    // Plan on every frame that has reached the planner, at the time it arrived, from the state
    // cfg.start picks (the newest plan's reference or the odometry), in the body frame of now.
    while (const auto f = frames.arrived(t)) {
      const auto& [ready_s, depth] = *f;
      const plan::StartState start = plan::start_state(cfg.start, pilot.latest(ready_s), vehicle.odometry());
      const plan::VehicleState& from = start.state;
      if (const std::optional<plan::PlanResult> r =
              pilot.replan(ready_s, depth, from, R_true, map.goal, &world, command_delay)) {
        ++result.plans;
        result.measured_starts += start.measured;
        result.stalls += r->stall ? 1 : 0;
        if (r->status == plan::PlanStatus::kOk) {
          tp.planned = true;
          tp.source = r->best().source;
          tp.chosen_anchor = r->best().anchor;
          tp.planning_latency_ms = r->latency_ms;
          if (observer) observer(PlanEvent{ready_s, *r, from.position, R_true, depth});
        } else {
          ++result.failed_plans;
          if (r->status == plan::PlanStatus::kPlannerError) {
            result.outcome = EpisodeOutcome::kPlannerError;
            result.error = r->error;
            break;
          }
        }
      }
    }
    if (result.outcome == EpisodeOutcome::kPlannerError) {
      result.trace.push_back(tp);
      break;
    }

    const TrackingCommand cmd = pilot.command(t, p_true, map.goal, dt);
    tp.command_position = cmd.position;
    tp.command_velocity = cmd.velocity;
    tp.command_acceleration = cmd.acceleration;
    tp.yaw_rad = cmd.yaw_rad;
    result.trace.push_back(tp);

    if (const auto outcome = outcome_at(p_true, t, map.goal, cfg.goal_radius_m, region, timeout)) {
      result.outcome = *outcome;
      break;
    }
    if (cfg.gust_at_s >= 0 && !pushed && t + 1e-9 >= cfg.gust_at_s) {
      vehicle.push(cfg.gust_velocity_mps);
      pushed = true;
    }
    const bool collided = vehicle.advance(reference, t, dt, pilot.yaw(), world, cfg.collision_distance_m);
    if (!vehicle.position().allFinite() || !vehicle.velocity().allFinite()) {
      // The simulation cannot go on (the model integrated a command it could not fly into NaN):
      // the flight ends here as failed, with what happened, and the others of a run go on.
      result.outcome = EpisodeOutcome::kPlannerError;
      result.error = "the simulated vehicle's state became non-finite at t = " + std::to_string(t + dt) +
                     " s after the command (" + std::to_string(cmd.position.x()) + ", " +
                     std::to_string(cmd.position.y()) + ", " + std::to_string(cmd.position.z()) + ")";
      break;
    }
    if (collided) {
      TracePoint last = result.trace.back();
      last.t = t + dt;
      last.position = vehicle.position();
      last.velocity = vehicle.velocity();
      last.planned = false;
      last.chosen_anchor = -1;
      result.trace.push_back(last);
      result.outcome = EpisodeOutcome::kCollision;
      break;
    }
  }
  result.end_time_s = result.trace.back().t;
  result.metrics = compute_metrics(result.trace, world);
  return result;
}

}  // namespace saga::sim
