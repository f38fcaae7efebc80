#include "saga/plan/safety/arrival_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "saga/core/error.hpp"
#include "saga/core/stopwatch.hpp"

namespace saga::plan {

void ArrivalOptions::validate() const {
  if (!(radius_m > 0) || !std::isfinite(radius_m)) throw error("arrival.radius_m must be > 0, got ", radius_m);
  if (!(clearance_m >= 0) || !std::isfinite(clearance_m))
    throw error("arrival.clearance_m must be >= 0, got ", clearance_m);
  if (!(blind_radius_m >= 0) || !std::isfinite(blind_radius_m))
    throw error("arrival.blind_radius_m must be >= 0, got ", blind_radius_m);
  // The search tries max / step durations: a step of 1e-9 s was 2e10 of them (a hang).
  if (!(duration_step_s >= 1e-3 && duration_step_s <= 1.0))
    throw error("arrival.duration_step_s: ", duration_step_s, " is out of range [0.001, 1] s");
  if (!(max_duration_s >= duration_step_s && max_duration_s <= 600.0))
    throw error("arrival.max_duration_s: ", max_duration_s, " is out of range [duration_step_s, 600] s");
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
    if (auto q = arrival_trajectory(start, r.goal_body, limits_, options_.search());
        q && check_path_in_depth(*q, *r.depth, camera_, options_.clearance_m, options_.blind_radius_m) ==
                 PathVerdict::kClear) {
      PlanResult result;
      Candidate c;
      c.source = PlanSource::kArrival;
      c.anchor = -1;
      c.terminal_body.position = r.goal_body;
      c.trajectory = *q;
      result.candidates.push_back(c);
      result.chosen = 0;
      result.latency_ms = ms_since(t0);
      return result;
    }
  }
  PlanResult result = base_->plan(r);  // validates the request as it always does
  // The whole step, the arrival check included.
  result.latency_ms = ms_since(t0);
  return result;
}

}  // namespace saga::plan
