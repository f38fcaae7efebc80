#pragma once
// What a planner is asked: the depth frame, the body-frame state and goal, where the vehicle is.
#include <limits>

#include "saga/core/types.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/world.hpp"

namespace saga::plan {

struct PlanRequest {
  const world::DepthImage* depth = nullptr;  // the camera's latest frame
  Vec3 velocity_body = Vec3::Zero();         // m/s, body frame
  Vec3 accel_body = Vec3::Zero();            // m/s^2, body frame
  Vec3 goal_body = Vec3::UnitX();            // m, goal relative to the vehicle, body frame
  // Where the plan starts in the world (odometry on a vehicle): the networks ignore it, the depth
  // check's memory places the points of its last frames by it and R_wb.
  Vec3 position_world = Vec3::Zero();
  Mat3 R_wb = Mat3::Identity();
  // When the frame was taken (s, any steady clock; NaN: unknown). The depth check keeps flying
  // its last path by it (CheckOptions::keep_previous); the networks ignore it.
  double time_s = std::numeric_limits<double>::quiet_NaN();
  // Privileged: the simulator's world, for the expert planner only (null on a vehicle).
  const world::World* world = nullptr;
};

// Throws saga::Error naming what is wrong with a request: no depth image or one whose size is not
// `width` x `height`, a depth pixel that is NaN, -inf or negative, a non-finite velocity,
// acceleration, goal or pose, a goal at the vehicle. Every planner that reads a part of the
// request calls this one check.
void validate(const PlanRequest& request, int width, int height);

}  // namespace saga::plan
