#include "saga/plan/arrival_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "saga/core/error.hpp"

namespace saga::plan {

void ArrivalOptions::validate() const {
  if (!(radius_m > 0) || !std::isfinite(radius_m)) throw error("arrival.radius_m must be > 0, got ", radius_m);
  if (!(clearance_m >= 0) || !std::isfinite(clearance_m))
    throw error("arrival.clearance_m must be >= 0, got ", clearance_m);
  if (!(blind_radius_m >= 0) || !std::isfinite(blind_radius_m))
    throw error("arrival.blind_radius_m must be >= 0, got ", blind_radius_m);
  if (!(duration_step_s > 0) || !(max_duration_s >= duration_step_s) || !std::isfinite(max_duration_s))
    throw error("arrival: duration_step_s must be > 0 and max_duration_s >= it, got ", duration_step_s, " and ",
                max_duration_s);
}

ArrivalOptions read_arrival_options(const Config& config) {
  ArrivalOptions o;
  SectionReader(config.section("arrival"), config.source() + ": arrival")
      .field("enabled", o.enabled)
      .field("radius_m", o.radius_m)
      .field("clearance_m", o.clearance_m)
      .field("blind_radius_m", o.blind_radius_m)
      .field("duration_step_s", o.duration_step_s)
      .field("max_duration_s", o.max_duration_s)
      .finish();
  o.validate();
  return o;
}

std::optional<Quintic> arrival_trajectory(const State& start, const Vec3& goal_body, const MotionLimits& limits,
                                          const ArrivalOptions& options) {
  State end;
  end.position = goal_body;
  // A start already beyond a limit (tracking overshoot) may keep to its own speed or acceleration.
  const double v_limit = std::max(limits.max_speed_mps, start.velocity.norm());
  const double a_limit = std::max(limits.max_accel_mps2, start.acceleration.norm());
  // No duration shorter than the straight distance at full speed can stay within the speed limit.
  const double step = options.duration_step_s;
  const double lower = std::max(step, step * std::floor((goal_body - start.position).norm() / v_limit / step));
  const auto sampled_within = [&](const Quintic& q) {  // a cheap necessary condition first
    for (int k = 1; k < 8; ++k) {
      const double t = q.duration() * k / 8;
      if (q.velocity(t).norm() > v_limit || q.acceleration(t).norm() > a_limit) return false;
    }
    return true;
  };
  for (double T = lower; T <= options.max_duration_s + 1e-9; T += step) {
    Quintic q(start, end, T);
    if (sampled_within(q) && q.max_speed() <= v_limit && q.max_acceleration() <= a_limit) return q;
  }
  return std::nullopt;
}

ArrivalPlanner::ArrivalPlanner(std::unique_ptr<Planner> base, const ArrivalOptions& options,
                               const MotionLimits& flight_limits, const world::CameraConfig& camera)
    : base_(std::move(base)), options_(options), limits_(flight_limits), camera_(camera) {
  if (!base_) throw error("the arrival planner needs a base planner");
  options_.validate();
  limits_.validate();
  camera_.validate();
}

PlanResult ArrivalPlanner::plan(const PlanRequest& r) {
  const auto t0 = std::chrono::steady_clock::now();
  if (options_.enabled && r.goal_body.allFinite() && r.velocity_body.allFinite() && r.accel_body.allFinite() &&
      r.goal_body.norm() <= options_.radius_m && r.goal_body.norm() >= 1e-3) {
    if (r.depth == nullptr) throw error("plan request has no depth image");
    State start;
    start.velocity = r.velocity_body;
    start.acceleration = r.accel_body;
    if (auto q = arrival_trajectory(start, r.goal_body, limits_, options_);
        q && path_clear_in_depth(*q, *r.depth, camera_, options_.clearance_m, options_.blind_radius_m)) {
      PlanResult result;
      Candidate c;
      c.anchor = kArrivalAnchor;
      c.terminal_body.position = r.goal_body;
      c.trajectory = *q;
      result.candidates.push_back(c);
      result.chosen = 0;
      result.latency_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      return result;
    }
  }
  PlanResult result = base_->plan(r);  // validates the request as it always does
  // The whole step, the arrival check included.
  result.latency_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

std::unique_ptr<Planner> with_arrival(std::unique_ptr<Planner> base, const Config& config, double speed_mps) {
  const ArrivalOptions options = read_arrival_options(config);
  if (!options.enabled) return base;
  return std::make_unique<ArrivalPlanner>(std::move(base), options, flight_limits(config, speed_mps),
                                          world::read_camera(config));
}

}  // namespace saga::plan
