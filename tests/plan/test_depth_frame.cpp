#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <set>

#include "saga/core/error.hpp"
#include "saga/core/random.hpp"
#include "saga/plan/safety/depth_frame.hpp"
#include "saga/world/geometric_world.hpp"
#include "support/scenes.hpp"
#include "support/error_message.hpp"

namespace saga::plan {
namespace {

using testing::clear;
using testing::sampled_max;
using testing::Scene;
using testing::straight;

TEST(DepthFrameCheck, OneFrameForManyPathsAgreesWithTheSingleCheck) {
  Rng rng(21);
  for (int scene = 0; scene < 30; ++scene) {
    Scene s;
    for (int k = 0; k < 6; ++k) s.random_pillar(rng, 2, 12, -6, 6, 0.15, 0.5);
    const world::DepthImage d = s.depth();
    const DepthFrameCheck frame(d, s.camera);
    for (int k = 0; k < 10; ++k) {
      const Quintic q = straight(testing::uniform3(rng, 2, 10, -5, 5, -0.8, 0.8));
      EXPECT_EQ(clear(frame.check(q, 0.5, 1.0)), clear(check_path_in_depth(q, d, s.camera, 0.5, 1.0)));
    }
  }
}

TEST(DepthFrameCheck, SaysWhyAPathIsNotClear) {
  // A pillar (radius 0.3) 6 m ahead, seen by a level camera at the origin.
  Scene s;
  s.pillar(6.0, 0.0, 0.3);
  const world::DepthImage d = s.depth();
  const DepthFrameCheck frame(d, s.camera);
  EXPECT_EQ(frame.check(straight(Vec3(4, 0, 0)), 0.5, 1.0), PathVerdict::kClear);
  EXPECT_EQ(frame.check(straight(Vec3(5.4, 0, 0)), 0.5, 1.0), PathVerdict::kInsideClearance);
  EXPECT_EQ(frame.check(straight(Vec3(10, 0, 0)), 0.5, 1.0), PathVerdict::kBehindSurface);  // through it
  EXPECT_EQ(frame.check(straight(Vec3(1.5, 6, 0)), 0.5, 1.0), PathVerdict::kOutOfView);     // beside the image
  EXPECT_EQ(frame.check(straight(Vec3(-4, 0, 0)), 0.5, 1.0), PathVerdict::kOutOfView);  // behind the camera
  // The near field: a point 0.3 m beside the path's first metre.
  const NearField near({Vec3(0.5, 0.3, 0.0)});
  EXPECT_EQ(near.check(straight(Vec3(4, 0, 0)), 0.5, 1.0), PathVerdict::kNearField);
  EXPECT_EQ(NearField({}).check(straight(Vec3(4, 0, 0)), 0.5, 1.0), PathVerdict::kClear);
  for (PathVerdict v : {PathVerdict::kClear, PathVerdict::kOutOfView, PathVerdict::kBehindSurface,
                        PathVerdict::kInsideClearance, PathVerdict::kNearField})
    EXPECT_STRNE(to_string(v), "?");
  EXPECT_STREQ(to_string(PathVerdict::kBehindSurface), "behind_surface");
}

TEST(NearField, HoldsAPathsFirstMetresToTheClearanceOrToNoCloserThanNow) {
  // A thin pole of points, vertical through (0, y0), from z = -1 to 1 every 0.05 m: a point's
  // distance to the nearest is at most 0.025 m more than to the pole's axis.
  const auto pole = [](double x0, double y0) {
    std::vector<Vec3> p;
    for (int k = -20; k <= 20; ++k) p.emplace_back(x0, y0, 0.05 * k);
    return NearField(p);
  };
  Rng rng(3);
  const NearField right = pole(0.0, -0.8);
  for (int k = 0; k < 50; ++k) {
    const Vec3 p = testing::uniform3(rng, -2, 2, -2, 2, -0.9, 0.9);
    const double axis = std::hypot(p.x(), p.y() + 0.8);
    EXPECT_GE(right.distance(p), axis - 1e-12);
    EXPECT_LE(right.distance(p), std::hypot(axis, 0.025) + 1e-12);
  }
  EXPECT_EQ(NearField({}).distance(Vec3::Zero()), std::numeric_limits<double>::infinity());
  // 0.8 m to the right: ahead is clear, towards it is not (within the first metre).
  EXPECT_TRUE(clear(right.check(straight(Vec3(10, 0, 0)), 0.5, 1.0)));
  EXPECT_FALSE(clear(right.check(straight(Vec3(0.6, -3, 0)), 0.5, 1.0)));
  EXPECT_TRUE(clear(right.check(straight(Vec3(0.6, -3, 0)), 0.5, 0.0)));  // nothing exempt, nothing held
  EXPECT_TRUE(clear(NearField({}).check(straight(Vec3(0.6, -3, 0)), 0.5, 1.0)));
  // Beyond the first metre it is the frame's business: a pole 2 m ahead on the path.
  EXPECT_TRUE(clear(pole(2.0, 0.0).check(straight(Vec3(10, 0, 0)), 0.5, 1.0)));
  EXPECT_FALSE(clear(pole(1.3, 0.0).check(straight(Vec3(10, 0, 0)), 0.5, 1.0)));
  // Already 0.3 m from a pole, inside the clearance: away and along are fine, closer is not
  // (straight towards (3, -3) passes 0.21 m from it).
  const NearField close = pole(0.0, -0.3);
  EXPECT_TRUE(clear(close.check(straight(Vec3(0, 3, 0)), 0.5, 1.0)));
  EXPECT_TRUE(clear(close.check(straight(Vec3(10, 0, 0)), 0.5, 1.0)));
  EXPECT_FALSE(clear(close.check(straight(Vec3(3, -3, 0)), 0.5, 1.0)));
  EXPECT_FALSE(clear(close.check(straight(Vec3(0, -3, 0)), 0.5, 1.0)));
}

TEST(SurfacePoints, EveryPointOnASurfaceWithinTheRadiusOnePerVoxel) {
  Rng rng(8);
  for (int scene = 0; scene < 8; ++scene) {
    Scene s;
    s.camera.pitch_deg = scene % 2 ? 10.0 : 0.0;  // the extrinsic pitch, as the check's frame has it
    for (int k = 0; k < 8; ++k) s.random_pillar(rng, 1.5, 9, -5, 5, 0.15, 0.5);
    const world::DepthImage d = s.depth();
    const world::GeometricWorld w(s.spec);
    int hits = 0;
    for (float v : d.depth) hits += world::DepthImage::is_hit(v);
    // A voxel too small to merge anything: one point per hit (of every second pixel and row).
    EXPECT_EQ(surface_points(d, s.camera, 1e9, 1e-6).size(), static_cast<size_t>(hits));
    int even = 0;
    for (int v = 0; v < d.height; v += 2)
      for (int u = 0; u < d.width; u += 2) even += world::DepthImage::is_hit(d.at(u, v));
    EXPECT_EQ(surface_points(d, s.camera, 1e9, 1e-6, 2).size(), static_cast<size_t>(even));
    const std::vector<Vec3> points = surface_points(d, s.camera, 4.0, 0.1);
    ASSERT_FALSE(points.empty());
    std::set<std::array<long, 3>> voxels;
    for (const Vec3& p : points) {
      EXPECT_LE(p.norm(), 4.0 + 1e-9);
      // Body frame: the scene's camera pose is the vehicle, unrotated.
      EXPECT_LT(std::abs(w.distance(s.pose.position + p)), 2e-3) << p.transpose();
      voxels.insert({std::lround(std::floor(p.x() / 0.1)), std::lround(std::floor(p.y() / 0.1)),
                     std::lround(std::floor(p.z() / 0.1))});
    }
    EXPECT_EQ(voxels.size(), points.size());  // no two in one voxel
  }
  Scene s;
  world::DepthImage small = s.depth();
  small.width = 80;
  EXPECT_NE(saga::testing::error_message([&] { surface_points(small, s.camera, 4.0, 0.1); }).find("80x"),
            std::string::npos);
  EXPECT_THROW(surface_points(s.depth(), s.camera, 4.0, 0.0), Error);
  EXPECT_THROW(surface_points(s.depth(), s.camera, 4.0, 0.1, 0), Error);
}

TEST(OpenSide, MeanNearestDepthOfTheMiddleBandPerHalf) {
  // Synthetic frames: each column's nearest hit in the band, capped at the range, no hit = range.
  Rng rng(5);
  const auto between = [&rng](int lo, int hi) { return lo + static_cast<int>(rng.below(static_cast<std::uint64_t>(hi - lo + 1))); };
  for (int trial = 0; trial < 50; ++trial) {
    world::DepthImage d;
    d.width = 2 * between(2, 40) + between(0, 1);  // odd widths too
    d.height = between(3, 30);
    d.depth.assign(static_cast<size_t>(d.width * d.height), world::DepthImage::kNoHit);
    for (auto& v : d.depth)
      if (rng.bernoulli(0.6)) v = static_cast<float>(rng.uniform(0.3, 30.0));
    const int band = between(0, d.height / 2);
    const double range = 20.0;
    double left = 0, right = 0;  // brute force
    for (int u = 0; u < d.width; ++u) {
      double nearest = range;
      for (int v = 0; v < d.height; ++v)
        if (std::abs(v - d.height / 2) <= band && d.at(u, v) < nearest) nearest = d.at(u, v);
      if (2 * u + 1 < d.width) left += nearest;
      if (2 * u + 1 > d.width) right += nearest;
    }
    EXPECT_EQ(open_side(d, band, range), left >= right ? 1 : -1) << "trial " << trial;
  }
  world::DepthImage empty;
  empty.width = 4, empty.height = 2;
  empty.depth.assign(8, world::DepthImage::kNoHit);
  EXPECT_EQ(open_side(empty, 1, 20.0), 1);  // a tie: left
  empty.depth.resize(7);
  EXPECT_NE(saga::testing::error_message([&] { open_side(empty, 1, 20.0); }).find("4x2"), std::string::npos);
}

}  // namespace
}  // namespace saga::plan
