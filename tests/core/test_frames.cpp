#include <gtest/gtest.h>

#include "saga/core/error.hpp"
#include "saga/core/frames.hpp"
#include "saga/core/random.hpp"

namespace saga {
namespace {

TEST(Frames, AttitudeConventions) {
  Pose p;
  p.yaw_rad = deg2rad(90);
  EXPECT_LT((world_from_body(p) * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-12);
  p = {};
  p.pitch_rad = deg2rad(30);  // nose up
  EXPECT_NEAR((world_from_body(p) * Vec3::UnitX()).z(), 0.5, 1e-12);
  p = {};
  p.roll_rad = deg2rad(30);  // right wing down: the left (body y) side goes up
  EXPECT_NEAR((world_from_body(p) * Vec3::UnitY()).z(), 0.5, 1e-12);
}

TEST(Frames, OpticalAxes) {
  const Mat3 R = body_from_optical(0.0);
  EXPECT_LT((R * Vec3::UnitZ() - Vec3::UnitX()).norm(), 1e-12);   // looks forward
  EXPECT_LT((R * Vec3::UnitX() + Vec3::UnitY()).norm(), 1e-12);   // image right = body -y
  EXPECT_LT((R * Vec3::UnitY() + Vec3::UnitZ()).norm(), 1e-12);   // image down = body -z
  const Mat3 P = body_from_optical(deg2rad(30));
  EXPECT_LT((P * Vec3::UnitZ() - Vec3(std::cos(deg2rad(30)), 0, 0.5)).norm(), 1e-12);
  EXPECT_NEAR(P.determinant(), 1.0, 1e-12);
}

TEST(Frames, BodyWorldRoundTrip) {
  Rng rng(3);
  for (int i = 0; i < 200; ++i) {
    Pose p;
    p.position = Vec3(rng.uniform(-9, 9), rng.uniform(-9, 9), rng.uniform(0, 5));
    p.yaw_rad = rng.uniform(-3, 3);
    p.pitch_rad = rng.uniform(-1, 1);
    p.roll_rad = rng.uniform(-1, 1);
    State w;
    w.position = Vec3::Random();
    w.velocity = Vec3::Random();
    w.acceleration = Vec3::Random();
    const State back = body_to_world(world_to_body(w, p), p);
    EXPECT_LT((back.position - w.position).norm(), 1e-12);
    EXPECT_LT((back.velocity - w.velocity).norm(), 1e-12);
    EXPECT_LT((back.acceleration - w.acceleration).norm(), 1e-12);
  }
  EXPECT_THROW(require_finite(Vec3(0, std::nan(""), 0), "goal"), Error);
}

TEST(Random, SameSeedSameNumbersAndKnownMoments) {
  Rng a(42), b(42);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.next_u64(), b.next_u64());
  Rng r(7);
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal(1.0, 2.0);
    sum += x;
    sum2 += x * x;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 1.0, 0.02);
  EXPECT_NEAR(var, 4.0, 0.06);
  for (int i = 0; i < 1000; ++i) {
    const double u = r.uniform(2, 3);
    EXPECT_GE(u, 2.0);
    EXPECT_LT(u, 3.0);
    EXPECT_LT(r.below(7), 7u);
  }
  EXPECT_NE(derive_seed(1, 0), derive_seed(1, 1));
}

}  // namespace
}  // namespace saga
