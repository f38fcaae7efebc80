#include "saga/plan/manoeuvres.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "saga/core/anchor_lattice.hpp"
#include "saga/core/error.hpp"

namespace saga::plan {

std::optional<Quintic> arrival_trajectory(const State& start, const Vec3& goal_body, const MotionLimits& limits,
                                          const StopSearch& search) {
  State end;
  end.position = goal_body;
  // A start already beyond a limit (tracking overshoot) may keep to its own speed or acceleration.
  const double v_limit = std::max(limits.max_speed_mps, start.velocity.norm());
  const double a_limit = std::max(limits.max_accel_mps2, start.acceleration.norm());
  // No duration shorter than the straight distance at full speed can stay within the speed limit.
  const double step = search.step_s;
  const double lower = std::max(step, step * std::floor((goal_body - start.position).norm() / v_limit / step));
  const auto sampled_within = [&](const Quintic& q) {  // a cheap necessary condition first
    for (int k = 1; k < 8; ++k) {
      const double t = q.duration() * k / 8;
      if (q.velocity(t).norm() > v_limit || q.acceleration(t).norm() > a_limit) return false;
    }
    return true;
  };
  for (double T = lower; T <= search.max_duration_s + 1e-9; T += step) {
    Quintic q(start, end, T);
    if (sampled_within(q) && q.max_speed() <= v_limit && q.max_acceleration() <= a_limit) return q;
  }
  return std::nullopt;
}

Quintic brake_trajectory(const State& start, double max_accel_mps2, double step_s) {
  if (!(max_accel_mps2 > 0) || !(step_s > 0)) throw error("brake: acceleration limit and step must be > 0");
  if (!start.velocity.allFinite() || !start.acceleration.allFinite()) throw error("brake: non-finite start state");
  // Decelerate at the limit from the first instant (the controller takes the step in the
  // feed-forward): a stop that ramps its deceleration up from the current acceleration would,
  // replanned at every frame, keep restarting its ramp and hardly slow down. Near rest, no
  // harder than stops within a quarter second.
  State from = start;
  const double v0 = start.velocity.norm();
  const double A = v0 > 1e-6 ? std::min(max_accel_mps2, v0 / 0.25) : max_accel_mps2;
  if (v0 > 1e-6) from.acceleration = -A * start.velocity / v0;
  const double a_limit = A * (1 + 1e-9);
  const auto stop = [&from](double T) {
    State end;
    end.position = from.position + from.velocity * (T / 2) + from.acceleration * (T * T / 12);
    return Quintic(from, end, T);
  };
  // The speed falls as v0 + a0 t + c t^2 + d t^3; no duration below v0 / A (a constant
  // deceleration at the limit) can stay within it.
  double T = std::max(step_s, step_s * std::floor(v0 / A / step_s));
  for (int k = 0; k < 100000; ++k, T += step_s) {
    Quintic q = stop(T);
    if (q.max_acceleration() <= a_limit) return q;
  }
  return stop(T);  // unreachable for finite input: the acceleration falls as 1 / T
}

std::vector<Vec3> escape_directions(const Vec3& toward_in) {
  static const std::vector<Vec3> directions = [] {
    std::vector<Vec3> d;
    for (double pitch : {0.0, 15.0, -15.0})
      for (double yaw : {0.0, 15.0, -15.0, 30.0, -30.0, 40.0, -40.0})
        d.push_back(primitive_rotation(deg2rad(yaw), deg2rad(pitch)) * Vec3::UnitX());
    return d;
  }();
  const Vec3 toward = toward_in.norm() > 1e-6 ? Vec3(toward_in.normalized()) : Vec3(Vec3::UnitX());
  std::vector<std::pair<double, Vec3>> by_angle;  // angle from `toward`, direction
  for (const Vec3& d : directions) by_angle.emplace_back(std::acos(std::clamp(d.dot(toward), -1.0, 1.0)), d);
  std::stable_sort(by_angle.begin(), by_angle.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<Vec3> sorted;
  for (const auto& e : by_angle) sorted.push_back(e.second);
  return sorted;
}

}  // namespace saga::plan
