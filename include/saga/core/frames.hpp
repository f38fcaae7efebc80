#pragma once
// Rotations and body/world conversions. R_wb maps body-frame vectors to the world frame.
#include "saga/core/types.hpp"

namespace saga {

Mat3 rot_x(double angle_rad);
Mat3 rot_y(double angle_rad);
Mat3 rot_z(double angle_rad);

// World-from-body rotation of a pose. Nose-up pitch is a negative rotation about body y.
Mat3 world_from_body(const Pose& pose);

// The pose (ZYX yaw, nose-up pitch, roll) of a position and a world-from-body rotation: the
// inverse of world_from_body.
Pose pose_of(const Vec3& position, const Mat3& R_wb);

// Body-from-optical rotation of a camera looking along body x, pitched up by camera_pitch_rad.
// Optical frame: z forward, x right, y down.
Mat3 body_from_optical(double camera_pitch_rad);

// Express a world-frame state in the body frame of `pose` (position relative to the vehicle).
State world_to_body(const State& world, const Pose& pose);
// Express a body-frame state in the world frame.
State body_to_world(const State& body, const Pose& pose);

// Throws saga::Error naming `what` when any component is NaN or infinite.
void require_finite(const Vec3& v, const char* what);

}  // namespace saga
