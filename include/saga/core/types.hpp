#pragma once
// Basic 3-D types. Units SI; world frame z up; body frame x forward, y left, z up.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace saga {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// Kinematic state of the vehicle in one frame (which one is said where it is used).
struct State {
  Vec3 position = Vec3::Zero();      // m
  Vec3 velocity = Vec3::Zero();      // m/s
  Vec3 acceleration = Vec3::Zero();  // m/s^2
};

// Vehicle pose in the world: position and ZYX Euler attitude (yaw about z, then pitch about the
// new y, then roll about the new x). Positive pitch lifts the nose (the body x axis points up).
struct Pose {
  Vec3 position = Vec3::Zero();  // m, world
  double yaw_rad = 0.0;
  double pitch_rad = 0.0;  // nose up positive
  double roll_rad = 0.0;   // right wing down positive
};

// A position command: what a planner's trajectory gives a position controller at one instant
// (Ego-planner's and Fast-planner's PositionCommand carries the same).
struct TrackingCommand {
  Vec3 position = Vec3::Zero();      // m, world
  Vec3 velocity = Vec3::Zero();      // m/s
  Vec3 acceleration = Vec3::Zero();  // m/s^2 (feed-forward)
  double yaw_rad = 0.0;
};

constexpr double kPi = 3.14159265358979323846;
constexpr double deg2rad(double deg) { return deg * kPi / 180.0; }
constexpr double rad2deg(double rad) { return rad * 180.0 / kPi; }
constexpr double kGravity = 9.81;  // m/s^2

}  // namespace saga
