#pragma once
// Scenes and helpers shared by the plan tests: straight quintics, a hand-built pillar scene
// with the camera at the origin, densely sampled maxima.
#include <algorithm>

#include "saga/core/quintic.hpp"
#include "saga/plan/safety/depth_frame.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/geometric_world.hpp"

namespace saga::plan::testing {

inline bool clear(PathVerdict v) { return v == PathVerdict::kClear; }

// A straight path at constant speed from the origin to `end`.
inline Quintic straight(const Vec3& end, double speed = 3.0) {
  State s, e;
  s.velocity = speed * end.normalized();
  e.position = end;
  e.velocity = speed * end.normalized();
  return Quintic(s, e, end.norm() / speed);
}

// A pillar map with the camera at the origin, looking along world x at 1.5 m.
struct Scene {
  world::MapSpec spec;
  Pose pose;
  world::CameraConfig camera;
  Scene() {
    spec.bounds = {Vec3(-20, -20, 0), Vec3(20, 20, 6)};
    pose.position = Vec3(0, 0, 1.5);
  }
  void pillar(double x, double y, double r) { spec.obstacles.emplace_back(world::Cylinder{Vec3(x, y, 0), Vec3(x, y, 8), r}); }
  world::DepthImage depth() const { return world::DepthCamera(camera).render(world::GeometricWorld(spec), pose); }
};

// Maximum speed (or acceleration) sampled densely: a lower bound on the true maximum,
// independent of Quintic's own.
inline double sampled_max(const Quintic& q, bool acceleration) {
  double m = 0.0;
  for (int k = 0; k <= 4000; ++k) {
    const double t = q.duration() * k / 4000;
    m = std::max(m, (acceleration ? q.acceleration(t) : q.velocity(t)).norm());
  }
  return m;
}

}  // namespace saga::plan::testing
