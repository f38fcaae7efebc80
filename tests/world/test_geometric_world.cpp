#include <gtest/gtest.h>

#include "saga/core/error.hpp"
#include "saga/core/random.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"
#include "support/random_maps.hpp"

namespace saga::world {
namespace {

TEST(GeometricWorld, IndexedDistanceEqualsBruteForce) {
  for (std::uint64_t seed : {1, 2, 3}) {
    for (double cell : {0.7, 2.0, 5.0}) {
      const GeometricWorld w(testing::mixed_map(seed), GridIndexConfig{cell});
      Rng rng(seed * 10);
      for (int i = 0; i < 3000; ++i) {
        // Include points outside the map and below the ground.
        Vec3 p = testing::random_point(rng, w.bounds(), 4.0);
        if (i % 10 == 0) p.z() = rng.uniform(-1, 0);
        EXPECT_DOUBLE_EQ(w.distance(p), w.distance_brute_force(p)) << p.transpose();
        // Without the ground: the nearest obstacle proper, and never further than with it.
        const double o = w.obstacle_distance(p);
        EXPECT_DOUBLE_EQ(o, w.obstacle_distance_brute_force(p)) << p.transpose();
        EXPECT_DOUBLE_EQ(w.distance(p), std::min(o, p.z())) << p.transpose();
      }
    }
  }
}

TEST(GeometricWorld, IndexedRaysEqualBruteForce) {
  for (std::uint64_t seed : {4, 5}) {
    const GeometricWorld w(testing::mixed_map(seed));
    Rng rng(seed);
    int hits = 0;
    for (int i = 0; i < 5000; ++i) {
      const Vec3 o = testing::random_point(rng, w.bounds(), i % 5 == 0 ? 8.0 : 0.0);
      const Vec3 d = testing::random_direction(rng) * rng.uniform(0.5, 2.0);
      const double tmax = rng.uniform(1, 40);
      const auto a = w.raycast(o, d, tmax), b = w.raycast_brute_force(o, d, tmax);
      ASSERT_EQ(a.has_value(), b.has_value()) << "ray " << i;
      if (a) {
        ++hits;
        EXPECT_DOUBLE_EQ(*a, *b);
      }
    }
    EXPECT_GT(hits, 1000);
  }
}

TEST(GeometricWorld, ObjectOrderRenderEqualsOneRayPerPixel) {
  const DepthCamera camera;
  for (std::uint64_t seed : {6, 7}) {
    const GeometricWorld w(testing::mixed_map(seed));
    Rng rng(seed);
    for (int i = 0; i < 12; ++i) {
      Pose pose;
      do {
        pose.position = testing::random_point(rng, w.bounds());
      } while (w.distance(pose.position) < 0.3);
      pose.yaw_rad = rng.uniform(-kPi, kPi);
      pose.pitch_rad = rng.uniform(-0.5, 0.5);
      pose.roll_rad = rng.uniform(-0.5, 0.5);
      const PinholeView view = camera.view(pose);
      std::vector<float> fast, slow;
      w.render_depth(view, fast);
      w.render_depth_per_ray(view, slow);
      ASSERT_EQ(fast.size(), slow.size());
      for (size_t k = 0; k < fast.size(); ++k) {
        ASSERT_EQ(DepthImage::is_hit(fast[k]), DepthImage::is_hit(slow[k])) << "pixel " << k << " pose " << i;
        if (DepthImage::is_hit(fast[k])) EXPECT_FLOAT_EQ(fast[k], slow[k]);
      }
    }
  }
}

TEST(GeometricWorld, DefaultPillarMapRendersLikePerRay) {
  const GeometricWorld w(generate_pillars({}, 7));
  const DepthCamera camera;
  Pose pose;
  pose.position = w.spec().start;
  std::vector<float> fast, slow;
  w.render_depth(camera.view(pose), fast);
  w.render_depth_per_ray(camera.view(pose), slow);
  int hits = 0;
  for (size_t k = 0; k < fast.size(); ++k) {
    ASSERT_EQ(DepthImage::is_hit(fast[k]), DepthImage::is_hit(slow[k]));
    if (DepthImage::is_hit(fast[k])) {
      ++hits;
      EXPECT_FLOAT_EQ(fast[k], slow[k]);
    }
  }
  EXPECT_GT(hits, static_cast<int>(fast.size() / 2));
}

// Found by fuzz_map_yaml: an obstacle 1e17 m away overflowed the grid's int size,
// and a query far outside the grid searched rings that grow with the distance.
TEST(GeometricWorld, FarObstaclesAreRefusedAndFarQueriesStayExact) {
  MapSpec spec = testing::mixed_map(1);
  spec.obstacles.push_back(Cylinder{Vec3(5e17, 0, 0), Vec3(5e17, 0, 3), 0.5});
  EXPECT_THROW(GeometricWorld{spec}, Error);
  const GeometricWorld w(testing::mixed_map(1));
  for (const Vec3& p : {Vec3(1e12, -3e11, 2), Vec3(-4e6, 0, 1), Vec3(0, 1e300, 1)}) {
    EXPECT_DOUBLE_EQ(w.distance(p), w.distance_brute_force(p)) << p.transpose();
    EXPECT_DOUBLE_EQ(w.obstacle_distance(p), w.obstacle_distance_brute_force(p)) << p.transpose();
  }
  EXPECT_FALSE(w.raycast(Vec3(1e12, 0, 1), Vec3(1, 0, 0), 50.0).has_value());
}

}  // namespace
}  // namespace saga::world
