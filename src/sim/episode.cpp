#include "saga/sim/episode.hpp"

#include <cmath>
#include <optional>

#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/core/random.hpp"

namespace saga::sim {

std::string to_string(EpisodeOutcome o) {
  switch (o) {
    case EpisodeOutcome::kSuccess: return "success";
    case EpisodeOutcome::kCollision: return "collision";
    case EpisodeOutcome::kTimeout: return "timeout";
    case EpisodeOutcome::kLeftMap: return "left_map";
  }
  return "?";
}

void EpisodeConfig::validate() const {
  if (!(max_speed_mps > 0) || !(camera_rate_hz > 0) || !(control_rate_hz > 0) || !(goal_radius_m > 0) ||
      !(collision_distance_m >= 0) || !(timeout_factor > 0) || !(yaw_rate_limit_rps > 0) ||
      !(odometry_rate_hz > 0) || !(odometry_position_sigma_m >= 0) || !(odometry_velocity_sigma_mps >= 0))
    throw error("episode config: speeds, rates, goal radius, timeout factor and yaw rate limit must be > 0, "
                "noise sigmas >= 0");
  if (yaw_policy != "yopo" && yaw_policy != "blend")
    throw error("episode.yaw_policy must be yopo or blend, got '", yaw_policy, "'");
  if (!(goal_yaw_weight >= 0 && goal_yaw_weight <= 1))
    throw error("episode.goal_yaw_weight must be in [0, 1], got ", goal_yaw_weight);
  if (!(max_yaw_from_velocity_deg >= 0 && max_yaw_from_velocity_deg <= 180))
    throw error("episode.max_yaw_from_velocity_deg must be in [0, 180] (180 = no limit), got ", max_yaw_from_velocity_deg);
}

std::optional<double> yaw_heading_target(const EpisodeConfig& cfg, double yaw, const Vec3& velocity,
                                         const Vec3& to_goal) {
  const Vec3 g(to_goal.x(), to_goal.y(), 0.0), v(velocity.x(), velocity.y(), 0.0);
  const bool moving = v.norm() > 0.1;
  Vec3 dir = Vec3::Zero();
  if (cfg.yaw_policy == "yopo") {
    if (g.norm() > 1e-9) {
      const double dpsi = std::remainder(std::atan2(g.y(), g.x()) - yaw, 2.0 * kPi);
      dir = 6.0 * std::abs(dpsi) / kPi * g.normalized();
    }
    if (moving) dir += v.normalized();
  } else {
    // As before 2026-12-16, to the last bit: the goal's share first, the velocity's added.
    dir = cfg.goal_yaw_weight * g.normalized();
    if (moving) dir += (1.0 - cfg.goal_yaw_weight) * v.normalized();
  }
  if (!(dir.head<2>().norm() > 1e-6)) return std::nullopt;
  return std::atan2(dir.y(), dir.x());
}

EpisodeConfig read_episode_config(const Config& config) {
  EpisodeConfig c;
  SectionReader(config.section("episode"), config.source() + ": episode")
      .field("max_speed_mps", c.max_speed_mps)
      .field("camera_rate_hz", c.camera_rate_hz)
      .field("control_rate_hz", c.control_rate_hz)
      .field("ideal_tracking", c.ideal_tracking)
      .field("plan_from_odometry", c.plan_from_odometry)
      .field("goal_radius_m", c.goal_radius_m)
      .field("collision_distance_m", c.collision_distance_m)
      .field("timeout_factor", c.timeout_factor)
      .field("timeout_extra_s", c.timeout_extra_s)
      .field("map_margin_m", c.map_margin_m)
      .field("yaw_rate_limit_rps", c.yaw_rate_limit_rps)
      .field("yaw_policy", c.yaw_policy)
      .field("goal_yaw_weight", c.goal_yaw_weight)
      .field("max_yaw_from_velocity_deg", c.max_yaw_from_velocity_deg)
      .field("look_until_reached", c.look_until_reached)
      .field("odometry_rate_hz", c.odometry_rate_hz)
      .field("odometry_position_sigma_m", c.odometry_position_sigma_m)
      .field("odometry_velocity_sigma_mps", c.odometry_velocity_sigma_mps)
      .field("depth_noise", c.depth_noise)
      .field("noise_seed", c.noise_seed)
      .finish();
  c.validate();
  return c;
}

namespace {

// The trajectory being flown: a body-frame quintic anchored at the state it was planned from.
struct ActiveTrajectory {
  bool valid = false;
  Quintic body;
  Mat3 R_wb = Mat3::Identity();
  Vec3 origin = Vec3::Zero();
  double t0 = 0.0;

  TrackingCommand sample(double t) const {
    TrackingCommand c;
    const double tau = std::min(t - t0, body.duration());
    c.position = origin + R_wb * body.position(tau);
    if (t - t0 <= body.duration()) {
      c.velocity = R_wb * body.velocity(tau);
      c.acceleration = R_wb * body.acceleration(tau);
    }  // past the end: hold the last point at rest (brake)
    return c;
  }
};

double wrap(double a) { return std::remainder(a, 2.0 * kPi); }

// Attitude of the ideal vehicle: thrust along a + g, heading from yaw (differential flatness).
Mat3 flat_attitude(const Vec3& acceleration, double yaw) {
  const Vec3 b3 = (acceleration + Vec3(0, 0, kGravity)).normalized();
  Vec3 b2 = b3.cross(Vec3(std::cos(yaw), std::sin(yaw), 0.0));
  if (b2.norm() < 1e-6) b2 = Vec3::UnitY();
  b2.normalize();
  Mat3 R;
  R.col(0) = b2.cross(b3);
  R.col(1) = b2;
  R.col(2) = b3;
  return R;
}

Pose pose_of(const Vec3& p, const Mat3& R) {
  Pose pose;
  pose.position = p;
  // ZYX Euler angles with nose-up pitch positive (saga::world_from_body).
  pose.yaw_rad = std::atan2(R(1, 0), R(0, 0));
  pose.pitch_rad = std::asin(std::clamp(R(2, 0), -1.0, 1.0));
  pose.roll_rad = std::atan2(R(2, 1), R(2, 2));
  return pose;
}

}  // namespace

EpisodeResult run_episode(const world::GeometricWorld& world, plan::Planner& planner, const EpisodeConfig& cfg,
                          const world::CameraConfig& camera_cfg, const QuadrotorParams& vehicle,
                          const ControllerGains& gains, const PlanObserver& observer) {
  cfg.validate();
  planner.reset();  // a new flight: nothing remembered from the last one
  const world::MapSpec& map = world.spec();
  world::CameraConfig cam_cfg = camera_cfg;
  if (cfg.depth_noise) cam_cfg.noise.enabled = true;
  const world::DepthCamera camera(cam_cfg);
  Rng depth_rng(derive_seed(cfg.noise_seed, 1)), odom_rng(derive_seed(cfg.noise_seed, 2));
  struct Odometry {
    Vec3 position, velocity, acceleration;
  } odom{map.start, Vec3::Zero(), Vec3::Zero()};
  const double odom_dt = 1.0 / cfg.odometry_rate_hz;
  double next_odom = 0.0;
  const So3Controller controller(vehicle, gains);
  const Vec3 route = map.goal - map.start;
  double yaw = std::atan2(route.y(), route.x());
  Quadrotor quad(vehicle, Quadrotor::hovering_at(map.start, yaw, vehicle));
  const double dt = 1.0 / cfg.control_rate_hz, camera_dt = 1.0 / cfg.camera_rate_hz;
  const double timeout = cfg.timeout_factor * route.norm() / cfg.max_speed_mps + cfg.timeout_extra_s;
  const world::Aabb region = map.bounds.expanded(cfg.map_margin_m);

  EpisodeResult result;
  ActiveTrajectory active;
  TrackingCommand hold;  // before the first plan: hover at the start
  hold.position = map.start;
  hold.yaw_rad = yaw;
  double next_frame = 0.0;
  world::DepthImage depth;
  const int substeps = std::max(1, static_cast<int>(std::lround(dt / vehicle.integration_dt_s)));
  Vec3 ideal_p = map.start, ideal_v = Vec3::Zero(), ideal_a = Vec3::Zero();
  Mat3 ideal_R = rot_z(yaw);
  // A heading the planner asked to look towards (PlanResult::look_yaw_rad): held until reached or
  // until a plan asks for nothing, which hands the yaw back to the velocity/goal blend.
  std::optional<double> look;

  for (int k = 0;; ++k) {
    const double t = k * dt;
    const TrackingCommand ref_now = active.valid ? active.sample(t) : hold;
    const Vec3 p_true = cfg.ideal_tracking ? ideal_p : quad.state().position;
    const Vec3 v_true = cfg.ideal_tracking ? ideal_v : quad.state().velocity;
    const Mat3 R_true = cfg.ideal_tracking ? ideal_R : quad.state().R_wb;

    TracePoint tp;
    tp.t = t;
    tp.position = p_true;
    tp.velocity = v_true;

    // A depth frame: plan from the reference (or the measured) state in the vehicle's body frame.
    if (t + 1e-9 >= next_frame) {
      next_frame += camera_dt;
      depth = camera.render(world, pose_of(p_true, R_true), cfg.depth_noise ? &depth_rng : nullptr);
      const Vec3 p0 = cfg.plan_from_odometry ? odom.position : ref_now.position;
      const Vec3 v0 = cfg.plan_from_odometry ? odom.velocity : ref_now.velocity;
      const Vec3 a0 = cfg.plan_from_odometry ? odom.acceleration : ref_now.acceleration;
      plan::PlanRequest req;
      req.depth = &depth;
      req.velocity_body = R_true.transpose() * v0;
      req.accel_body = R_true.transpose() * a0;
      req.goal_body = R_true.transpose() * (map.goal - p0);
      req.position_world = p0;
      req.R_wb = R_true;
      req.time_s = t;
      req.world = &world;
      if (req.goal_body.norm() > 1e-3) {
        const plan::PlanResult r = planner.plan(req);
        ++result.plans;
        if (r.status == plan::PlanStatus::kOk) {
          active.valid = true;
          active.body = r.best().trajectory;
          active.R_wb = R_true;
          active.origin = p0;
          active.t0 = t;
          tp.chosen_anchor = r.best().anchor;
          tp.planning_latency_ms = r.latency_ms;
          if (!std::isfinite(r.look_yaw_rad)) {
            // With look_until_reached a turn once begun is finished first.
            if (!cfg.look_until_reached || !look || std::abs(wrap(*look - yaw)) < 1e-6) look.reset();
          } else if (!look || std::abs(wrap(*look - yaw)) < 1e-6) {
            look = wrap(yaw + r.look_yaw_rad);  // reached (or none yet): look further, by this frame
          }
          if (observer) observer(t, r, p0, R_true);
        } else {
          ++result.failed_plans;
        }
      }
    }

    TrackingCommand cmd = active.valid ? active.sample(t) : hold;
    // Yaw: towards where the planner asked to look, else the yaw policy's heading; rate limited.
    const bool moving = cmd.velocity.head<2>().norm() > 0.1;
    const std::optional<double> heading = yaw_heading_target(cfg, yaw, cmd.velocity, map.goal - p_true);
    if (look || heading) {
      double target = look ? *look : *heading;
      if (!look && moving && cfg.max_yaw_from_velocity_deg < 180) {
        const double along = std::atan2(cmd.velocity.y(), cmd.velocity.x());
        const double off = deg2rad(cfg.max_yaw_from_velocity_deg);
        target = wrap(along + std::clamp(wrap(target - along), -off, off));
      }
      const double step = std::clamp(wrap(target - yaw), -cfg.yaw_rate_limit_rps * dt, cfg.yaw_rate_limit_rps * dt);
      yaw = wrap(yaw + step);
    }
    cmd.yaw_rad = yaw;
    tp.command_position = cmd.position;
    tp.command_velocity = cmd.velocity;
    tp.command_acceleration = cmd.acceleration;
    tp.yaw_rad = yaw;
    result.trace.push_back(tp);

    // Outcomes, checked on the state at this control tick.
    if ((p_true - map.goal).norm() <= cfg.goal_radius_m) {
      result.outcome = EpisodeOutcome::kSuccess;
      break;
    }
    if (!region.contains(p_true)) {
      result.outcome = EpisodeOutcome::kLeftMap;
      break;
    }
    if (t >= timeout) {
      result.outcome = EpisodeOutcome::kTimeout;
      break;
    }

    // Advance to the next tick, checking for collisions at the physics rate.
    bool collided = false;
    const auto sample_odometry = [&](double ts, const Vec3& p, const Vec3& v, const Vec3& a) {
      while (ts + 1e-9 >= next_odom) {
        next_odom += odom_dt;
        odom.position = p + Vec3(odom_rng.normal(0, cfg.odometry_position_sigma_m), odom_rng.normal(0, cfg.odometry_position_sigma_m),
                                 odom_rng.normal(0, cfg.odometry_position_sigma_m));
        odom.velocity = v + Vec3(odom_rng.normal(0, cfg.odometry_velocity_sigma_mps),
                                 odom_rng.normal(0, cfg.odometry_velocity_sigma_mps),
                                 odom_rng.normal(0, cfg.odometry_velocity_sigma_mps));
        odom.acceleration = a;
      }
    };
    if (cfg.ideal_tracking) {
      for (int s = 1; s <= substeps && !collided; ++s) {
        const double ts = t + dt * s / substeps;
        const TrackingCommand c = active.valid ? active.sample(ts) : hold;
        ideal_p = c.position;
        ideal_v = c.velocity;
        ideal_a = c.acceleration;
        sample_odometry(ts, ideal_p, ideal_v, ideal_a);
        collided = world.distance(ideal_p) < cfg.collision_distance_m;
      }
      ideal_R = flat_attitude(ideal_a, yaw);
    } else {
      for (int s = 0; s < substeps && !collided; ++s) {
        const double ts = t + dt * s / substeps;
        TrackingCommand c = active.valid ? active.sample(ts) : hold;
        c.yaw_rad = yaw;
        quad.step(controller.compute(quad.state(), c), dt / substeps);
        sample_odometry(ts + dt / substeps, quad.state().position, quad.state().velocity, quad.state().acceleration);
        collided = world.distance(quad.state().position) < cfg.collision_distance_m;
      }
    }
    if (collided) {
      TracePoint last = result.trace.back();
      last.t = t + dt;
      last.position = cfg.ideal_tracking ? ideal_p : quad.state().position;
      last.velocity = cfg.ideal_tracking ? ideal_v : quad.state().velocity;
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
