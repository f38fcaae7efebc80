#include "saga/plan/classical/classical_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/core/stopwatch.hpp"
#include "saga/plan/classical/map_checks.hpp"
#include "saga/plan/classical/replan_fsm.hpp"
#include "saga/plan/manoeuvres.hpp"

namespace saga::plan {

namespace {

// The same curve in the body frame of a plan (R_wb, origin): B-splines are affine invariant.
UniformBspline to_body(const UniformBspline& world, const Mat3& R_wb, const Vec3& origin) {
  std::vector<Vec3> q = world.control_points();
  for (Vec3& c : q) c = R_wb.transpose() * (c - origin);
  return UniformBspline(std::move(q), world.knot_span());
}

}  // namespace

ClassicalPlanner::ClassicalPlanner(const ReplanRules& rules, const mapping::OccupancyConfig& map,
                                   const world::CameraConfig& camera)
    : rules_(rules), map_config_(map), camera_(camera), map_(map) {
  camera_.validate();
  rules_.validate();
}

void ClassicalPlanner::reset() {
  map_ = mapping::OccupancyMap(map_config_);
  flying_.reset();
}

PlanResult ClassicalPlanner::plan(const PlanRequest& r) {
  const auto t0 = std::chrono::steady_clock::now();
  validate(r, camera_.intrinsics.width, camera_.intrinsics.height);
  PlanResult result;
  // The frame into the map.
  const auto tm = std::chrono::steady_clock::now();
  map_.move_to(r.position_world);
  map_.fuse(*r.depth, camera_, pose_of(r.position_world, r.R_wb));
  result.parts.map_ms = ms_since(tm);

  const Vec3 p = r.position_world, v = r.R_wb * r.velocity_body, a = r.R_wb * r.accel_body;
  const Vec3 goal = p + r.R_wb * r.goal_body;
  const bool timed = std::isfinite(r.time_s);
  const auto finish = [&](PlanSource source, const Trajectory& t) {
    result.candidates.push_back(manoeuvre(source, t));
    result.chosen = 0;
    result.latency_ms = ms_since(t0);
    return result;
  };
  const auto keep = [&]() -> std::optional<Trajectory> {
    if (!flying_ || !timed) return std::nullopt;
    const double tau = r.time_s - flying_->t_start;
    if (!(tau >= 0 && tau < flying_->spline.duration())) return std::nullopt;
    return Trajectory(to_body(flying_->spline, r.R_wb, p), tau);
  };

  ReplanInputs in;
  in.flying = flying_.has_value();
  in.timed = timed;
  if (in.flying && timed) {
    const UniformBspline& b = flying_->spline;
    in.tau_s = r.time_s - flying_->t_start;
    in.duration_s = b.duration();
    if (in.tau_s < in.duration_s)
      in.blocked_at_s = first_blocked(map_, b, in.tau_s, std::max(in.tau_s, rules_.check_fraction * b.duration()));
    in.goal_distance_m = (goal - p).norm();
    in.flown_m = (p - flying_->start).norm();
  }
  switch (decide_replan(rules_, in)) {
    case ReplanState::kEmergency: {
      // The brake from the reference state, and a fresh plan on the next frame.
      flying_.reset();
      State s;
      s.velocity = r.velocity_body;
      s.acceleration = r.accel_body;
      return finish(PlanSource::kBrake, brake_trajectory(s, rules_.brake_acc_mps2));
    }
    case ReplanState::kExecute:
      if (const auto rest = keep()) return finish(PlanSource::kKeep, *rest);
      break;  // a clock that went back: plan anew
    case ReplanState::kNewTrajectory:
    case ReplanState::kReplan:
      break;
  }
  if (const auto b = replan(p, v, a, goal, result)) {
    flying_ = Flying{*b, timed ? r.time_s : 0.0, p};
    return finish(PlanSource::kSpline, Trajectory(to_body(*b, r.R_wb, p)));
  }
  // No new plan: fly on along the current one while it is clear, else report the failure (the
  // vehicle then keeps its last trajectory and holds its end).
  if (const auto rest = keep(); rest && !first_blocked(map_, flying_->spline, r.time_s - flying_->t_start,
                                                       flying_->spline.duration()))
    return finish(PlanSource::kKeep, *rest);
  result.status = PlanStatus::kNoFeasibleCandidate;
  result.latency_ms = ms_since(t0);
  return result;
}

}  // namespace saga::plan
