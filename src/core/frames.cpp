#include "saga/core/frames.hpp"

#include <algorithm>
#include <cmath>

#include <cmath>

#include "saga/core/error.hpp"

namespace saga {

Mat3 rot_x(double a) {
  Mat3 r;
  const double c = std::cos(a), s = std::sin(a);
  r << 1, 0, 0, 0, c, -s, 0, s, c;
  return r;
}

Mat3 rot_y(double a) {
  Mat3 r;
  const double c = std::cos(a), s = std::sin(a);
  r << c, 0, s, 0, 1, 0, -s, 0, c;
  return r;
}

Mat3 rot_z(double a) {
  Mat3 r;
  const double c = std::cos(a), s = std::sin(a);
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

Mat3 world_from_body(const Pose& pose) {
  // Body frame is x forward, y left, z up: a nose-up pitch turns x towards +z, which is a
  // negative rotation about y; a right-wing-down roll is a positive rotation about x.
  return rot_z(pose.yaw_rad) * rot_y(-pose.pitch_rad) * rot_x(pose.roll_rad);
}

Mat3 body_from_optical(double camera_pitch_rad) {
  Mat3 optical_axes;  // columns: optical x (right), y (down), z (forward) in the level camera
  optical_axes << 0, 0, 1,  //
      -1, 0, 0,             //
      0, -1, 0;
  return rot_y(-camera_pitch_rad) * optical_axes;
}

State world_to_body(const State& world, const Pose& pose) {
  const Mat3 R_bw = world_from_body(pose).transpose();
  State b;
  b.position = R_bw * (world.position - pose.position);
  b.velocity = R_bw * world.velocity;
  b.acceleration = R_bw * world.acceleration;
  return b;
}

State body_to_world(const State& body, const Pose& pose) {
  const Mat3 R_wb = world_from_body(pose);
  State w;
  w.position = R_wb * body.position + pose.position;
  w.velocity = R_wb * body.velocity;
  w.acceleration = R_wb * body.acceleration;
  return w;
}

void require_finite(const Vec3& v, const char* what) {
  if (!v.allFinite()) {
    throw error(what, " must be finite, got (", v.x(), ", ", v.y(), ", ", v.z(), ")");
  }
}

Pose pose_of(const Vec3& p, const Mat3& R) {
  Pose pose;
  pose.position = p;
  pose.yaw_rad = std::atan2(R(1, 0), R(0, 0));
  pose.pitch_rad = std::asin(std::clamp(R(2, 0), -1.0, 1.0));
  pose.roll_rad = std::atan2(R(2, 1), R(2, 2));
  return pose;
}

}  // namespace saga
