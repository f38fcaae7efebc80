#pragma once
// Small seeded maps of every obstacle type for the world tests.
#include "saga/core/random.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/map.hpp"

namespace saga::world::testing {

// A 20 x 12 m map mixing pillars, tilted trunks, boxes and rings.
inline MapSpec mixed_map(std::uint64_t seed) {
  Rng rng(seed);
  MapSpec m;
  m.generator = "test-mixed";
  m.seed = seed;
  m.bounds = {Vec3(-10, -6, 0), Vec3(10, 6, 5)};
  m.start = Vec3(-9, 0, 1.5);
  m.goal = Vec3(9, 0, 1.5);
  for (int i = 0; i < 25; ++i) {
    const double x = rng.uniform(-10, 10), y = rng.uniform(-6, 6);
    m.obstacles.emplace_back(Cylinder{Vec3(x, y, 0), Vec3(x, y, rng.uniform(3, 7)), rng.uniform(0.1, 0.6)});
  }
  for (int i = 0; i < 8; ++i) {
    const Vec3 base(rng.uniform(-10, 10), rng.uniform(-6, 6), -0.05);
    const Vec3 tilt(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), 1.0);
    m.obstacles.emplace_back(Cylinder{base, base + rng.uniform(4, 8) * tilt.normalized(), rng.uniform(0.1, 0.4)});
  }
  for (int i = 0; i < 5; ++i) {
    m.obstacles.emplace_back(Box{Vec3(rng.uniform(-10, 10), rng.uniform(-6, 6), rng.uniform(0.5, 2)),
                                 Vec3(rng.uniform(0.2, 3), rng.uniform(0.1, 0.4), rng.uniform(0.5, 2)),
                                 rng.uniform(0, kPi)});
  }
  for (int i = 0; i < 5; ++i) {
    m.obstacles.emplace_back(Ring{Vec3(rng.uniform(-10, 10), rng.uniform(-6, 6), rng.uniform(1.5, 3)),
                                  rng.uniform(0, kPi), rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5),
                                  rng.uniform(0.05, 0.2)});
  }
  return m;
}

inline Vec3 random_point(Rng& rng, const Aabb& b, double margin = 0.0) {
  return Vec3(rng.uniform(b.min.x() - margin, b.max.x() + margin), rng.uniform(b.min.y() - margin, b.max.y() + margin),
              rng.uniform(b.min.z() + 0.05, b.max.z() + margin));
}

inline Vec3 random_direction(Rng& rng) {
  Vec3 d;
  do {
    d = Vec3(rng.normal(), rng.normal(), rng.normal());
  } while (d.norm() < 1e-3);
  return d.normalized();
}

}  // namespace saga::world::testing
