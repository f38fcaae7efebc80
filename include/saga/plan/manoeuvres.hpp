#pragma once
// How to move when the chosen plan is not a lattice candidate: the manoeuvres of the arrival stop
// and of the depth check. Each is a quintic from the vehicle's state (body frame, at the origin)
// that keeps to the flight's speed and acceleration limits.
#include <optional>
#include <vector>

#include "saga/core/decode.hpp"
#include "saga/core/quintic.hpp"
#include "saga/core/types.hpp"

namespace saga::plan {

// The duration grid a stop is searched on: the shortest feasible duration that is a multiple of
// `step_s` (from the straight distance at full speed up), none beyond `max_duration_s`.
struct StopSearch {
  double step_s = 0.05;
  double max_duration_s = 20.0;
};

// A stop: a quintic from `start` to `goal_body` at rest whose speed and acceleration stay within
// `limits` (or within the start's own speed and acceleration where those are higher), with the
// shortest such duration on the search's grid; nullopt when there is none up to max_duration_s.
std::optional<Quintic> arrival_trajectory(const State& start, const Vec3& goal_body, const MotionLimits& limits,
                                          const StopSearch& search = {});

// The brake: a quintic from `start` (body frame) to rest straight ahead, decelerating at
// A = min(`max_accel_mps2`, |v0| / 0.25 s) from its first instant (the start's own acceleration
// is replaced), the shortest on a `step_s` grid that stays within A; its speed falls as a cubic,
// ending with zero acceleration.
Quintic brake_trajectory(const State& start, double max_accel_mps2, double step_s = 0.05);

// The depth check's escapes: directions at yaw 0, +-15, +-30, +-40 deg by pitch 0, +-15 deg (body
// frame), ordered by their angle from `toward` (nearest first; a zero `toward` is straight ahead).
std::vector<Vec3> escape_directions(const Vec3& toward);

}  // namespace saga::plan
