#include "saga/plan/ego_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/plan/manoeuvres.hpp"

namespace saga::plan {

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}


// The same curve in the body frame of a plan (R_wb, origin): B-splines are affine invariant.
UniformBspline to_body(const UniformBspline& world, const Mat3& R_wb, const Vec3& origin) {
  std::vector<Vec3> q = world.control_points();
  for (Vec3& c : q) c = R_wb.transpose() * (c - origin);
  return UniformBspline(std::move(q), world.knot_span());
}


}  // namespace

EgoPlanner::EgoPlanner(const EgoOptions& options, const mapping::OccupancyConfig& map, const world::CameraConfig& camera)
    : options_(options), map_config_(map), camera_(camera), map_(map) {
  options_.validate();
  camera_.validate();
}

void EgoPlanner::reset() {
  map_ = mapping::OccupancyMap(map_config_);
  flying_.reset();
}

std::optional<double> EgoPlanner::first_collision(const UniformBspline& b, double from, double to) const {
  const double step = map_.config().resolution_m / 2;
  const double speed = std::max(b.max_axis_velocity() * std::sqrt(3.0), 1e-3);
  const int samples = std::max(1, static_cast<int>(std::ceil((to - from) * speed / step)));
  for (int k = 0; k <= samples; ++k) {
    const double t = from + (to - from) * k / samples;
    if (map_.blocked(b.position(t))) return t;
  }
  return std::nullopt;
}

std::optional<UniformBspline> EgoPlanner::replan(const Vec3& p, const Vec3& v, const Vec3& a, const Vec3& goal,
                                                 PlanResult& result) {
  const double vmax = options_.max_vel_mps;
  // The local target: on the line to the goal, moving on at full speed, or the goal at rest.
  const Vec3 to_goal = goal - p;
  const double L = to_goal.norm();
  State start, end;
  start.position = p;
  start.velocity = v;
  start.acceleration = a;
  if (L <= options_.local_target_m) {
    end.position = goal;
  } else {
    end.position = p + to_goal / L * options_.local_target_m;
    end.velocity = vmax * to_goal / L;
  }
  const double dist = (end.position - p).norm();
  if (!(dist > 1e-3)) return std::nullopt;
  const double cruise = dist / vmax;
  const double T = std::clamp(2 * dist / std::max(v.norm() + end.velocity.norm(), 1e-6), cruise, 4 * cruise + 1.0);
  const Quintic initial(start, end, T);
  const double ts = std::min(options_.control_spacing_m / vmax, T / 4);
  const UniformBspline b = UniformBspline::from_quintic(initial, ts);
  EgoOptimizer optimizer(options_, map_);
  const OptimiseResult r = optimizer.optimise(b);
  result.parts.search_ms += r.search_ms;
  result.parts.optimise_ms += r.optimise_ms;
  if (!r.ok) return std::nullopt;
  return r.spline;
}

PlanResult EgoPlanner::plan(const PlanRequest& r) {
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

  bool must_replan = !flying_ || !timed;
  if (!must_replan) {
    const UniformBspline& b = flying_->spline;
    const double tau = r.time_s - flying_->t_start;
    if (!(tau < b.duration())) {
      must_replan = true;
    } else if (const auto hit = first_collision(b, tau, std::max(tau, options_.check_fraction * b.duration()))) {
      if (*hit - tau < options_.emergency_s) {
        // Emergency stop: the brake from the reference state, and a fresh plan on the next frame.
        flying_.reset();
        State s;
        s.velocity = r.velocity_body;
        s.acceleration = r.accel_body;
        return finish(PlanSource::kBrake, brake_trajectory(s, options_.max_acc_mps2));
      }
      must_replan = true;
    } else if ((p - flying_->start).norm() > options_.replan_distance_m &&
               (goal - p).norm() > options_.no_replan_goal_m) {
      must_replan = true;
    }
  }
  if (!must_replan) return finish(PlanSource::kKeep, *keep());
  if (const auto b = replan(p, v, a, goal, result)) {
    flying_ = Flying{*b, timed ? r.time_s : 0.0, p};
    return finish(PlanSource::kSpline, Trajectory(to_body(*b, r.R_wb, p)));
  }
  // No new plan: fly on along the current one while it is clear, else report the failure (the
  // vehicle then keeps its last trajectory and holds its end).
  if (const auto rest = keep(); rest && !first_collision(flying_->spline, r.time_s - flying_->t_start,
                                                         flying_->spline.duration()))
    return finish(PlanSource::kKeep, *rest);
  result.status = PlanStatus::kNoFeasibleCandidate;
  result.latency_ms = ms_since(t0);
  return result;
}

}  // namespace saga::plan
