#pragma once
// Scenes and helpers shared by the plan tests: straight quintics, a hand-built pillar scene
// with the camera at the origin, densely sampled maxima.
#include <algorithm>

#include "saga/core/quintic.hpp"
#include "saga/core/random.hpp"
#include "saga/plan/safety/depth_frame.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/geometric_world.hpp"

namespace saga::plan::testing {

inline bool clear(PathVerdict v) { return v == PathVerdict::kClear; }

// Three uniform draws, the last coordinate first: the order GCC gave the unsequenced arguments
// of Vec3(rng.uniform(...), rng.uniform(...), rng.uniform(...)) these tests were written with
// (clang gives the other), so that every compiler builds the same seeded scenes.
inline Vec3 uniform3(Rng& rng, double x0, double x1, double y0, double y1, double z0, double z1) {
  const double z = rng.uniform(z0, z1);
  const double y = rng.uniform(y0, y1);
  const double x = rng.uniform(x0, x1);
  return Vec3(x, y, z);
}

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
  // A pillar at a random place and radius (uniform3's order of draws).
  void random_pillar(Rng& rng, double x0, double x1, double y0, double y1, double r0, double r1) {
    const Vec3 d = uniform3(rng, x0, x1, y0, y1, r0, r1);
    pillar(d.x(), d.y(), d.z());
  }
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
