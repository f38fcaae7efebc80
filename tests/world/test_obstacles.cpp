#include <gtest/gtest.h>

#include <cmath>

#include "saga/core/error.hpp"
#include "saga/core/random.hpp"
#include "saga/world/obstacles.hpp"
#include "support/random_maps.hpp"

namespace saga::world {
namespace {

using testing::random_direction;

// Analytic first hit of a ray with a vertical cylinder (x-y circle + height check, caps included).
std::optional<double> analytic_pillar(const Vec3& c, double r, double h, const Vec3& o, const Vec3& d) {
  const double ox = o.x() - c.x(), oy = o.y() - c.y();
  const double A = d.x() * d.x() + d.y() * d.y(), B = 2 * (ox * d.x() + oy * d.y()), C = ox * ox + oy * oy - r * r;
  std::vector<double> ts;
  if (A > 0) {
    const double disc = B * B - 4 * A * C;
    if (disc >= 0) {
      for (double s : {-1.0, 1.0}) {
        const double t = (-B + s * std::sqrt(disc)) / (2 * A);
        const double z = o.z() + t * d.z();
        if (t > 0 && z >= c.z() && z <= c.z() + h) ts.push_back(t);
      }
    }
  }
  if (d.z() != 0) {
    for (double zc : {c.z(), c.z() + h}) {
      const double t = (zc - o.z()) / d.z();
      const double x = ox + t * d.x(), y = oy + t * d.y();
      if (t > 0 && x * x + y * y <= r * r) ts.push_back(t);
    }
  }
  if (ts.empty()) return std::nullopt;
  return *std::min_element(ts.begin(), ts.end());
}

TEST(Cylinder, RayEqualsAnalyticRayCylinderDistance) {
  const Cylinder p{Vec3(5, 0, 0), Vec3(5, 0, 6), 0.5};
  const auto t = p.intersect(Vec3(0, 0, 1.5), Vec3(1, 0, 0), 0, 100);
  ASSERT_TRUE(t);
  EXPECT_NEAR(*t, 4.5, 1e-12);
  Rng rng(1);
  int hits = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec3 o(rng.uniform(-3, 13), rng.uniform(-8, 8), rng.uniform(-1, 8));
    const Vec3 target(rng.uniform(4, 6), rng.uniform(-1, 1), rng.uniform(-1, 7));
    const Vec3 d = (target - o) * rng.uniform(0.2, 3.0);  // not unit length on purpose
    if ((Vec3(o.x() - 5, o.y(), 0)).norm() < 0.5 && o.z() >= 0 && o.z() <= 6) continue;  // inside
    const auto a = analytic_pillar(Vec3(5, 0, 0), 0.5, 6, o, d);
    const auto b = p.intersect(o, d, 0, 1e9);
    ASSERT_EQ(a.has_value(), b.has_value()) << "trial " << i;
    if (a) {
      ++hits;
      EXPECT_NEAR(*a, *b, 1e-9 * (1 + *a));
    }
  }
  EXPECT_GT(hits, 5000);
}

TEST(Cylinder, SignedDistanceClosedForm) {
  const Cylinder p{Vec3(1, 2, 0), Vec3(1, 2, 4), 0.5};
  EXPECT_NEAR(p.signed_distance(Vec3(3, 2, 2)), 1.5, 1e-12);                     // beside
  EXPECT_NEAR(p.signed_distance(Vec3(1, 2, 6)), 2.0, 1e-12);                     // above the top
  EXPECT_NEAR(p.signed_distance(Vec3(1 + 0.5 + 3, 2, 8)), 5.0, 1e-12);           // off the rim: 3-4-5
  EXPECT_NEAR(p.signed_distance(Vec3(1.2, 2, 2)), -0.3, 1e-12);                  // inside, nearer the side
  EXPECT_NEAR(p.signed_distance(Vec3(1, 2, 3.9)), -0.1, 1e-12);                  // inside, nearer the top
}

// For each obstacle type: a reported hit lies on the surface, the ray is outside before it, and a
// reported miss never touches the solid (brute-force sampling along the ray).
template <typename O>
void check_ray_consistency(const O& ob, std::uint64_t seed) {
  Rng rng(seed);
  const Aabb b = ob.bounds().expanded(2.0);
  int hits = 0;
  for (int i = 0; i < 3000; ++i) {
    const Vec3 o = testing::random_point(rng, b);
    if (ob.signed_distance(o) <= 0.01) continue;
    const Vec3 target = testing::random_point(rng, ob.bounds());
    const Vec3 d = (target - o) * rng.uniform(0.5, 2.0);
    const auto t = ob.intersect(o, d, 0.0, 1e9);
    const double t_end = t ? *t : 3.0;
    double min_before = 1e9;
    for (int k = 0; k < 400; ++k) min_before = std::min(min_before, ob.signed_distance(o + (t_end * k / 400.0) * d));
    if (t) {
      ++hits;
      EXPECT_NEAR(ob.signed_distance(o + *t * d), 0.0, 1e-7) << "trial " << i;
      EXPECT_GT(min_before, -1e-7) << "trial " << i << ": the ray entered the solid before the reported hit";
    } else {
      EXPECT_GT(min_before, -1e-7) << "trial " << i << ": reported a miss but the ray passes through the solid";
    }
    // Hits lie inside the bounds.
    if (t) EXPECT_TRUE(ob.bounds().expanded(1e-9).contains(o + *t * d));
  }
  EXPECT_GT(hits, 500);
}

TEST(Obstacles, RayHitsAreExactAndMissesAreReal) {
  check_ray_consistency(Cylinder{Vec3(0, 0, -0.1), Vec3(1, 0.5, 5), 0.4}, 2);
  check_ray_consistency(Box{Vec3(0, 0, 1), Vec3(2, 0.2, 1), 0.7}, 3);
  check_ray_consistency(Ring{Vec3(0, 0, 2), 0.4, 1.5, 0.8, 0.15}, 4);
  check_ray_consistency(Ring{Vec3(0, 0, 2), 1.1, 1.0, 1.0, 0.1}, 5);
}

// Signed distance against brute force: the minimum distance to dense surface samples.
TEST(Obstacles, SignedDistanceMatchesSurfaceSampling) {
  Rng rng(6);
  const Ring ring{Vec3(0, 0, 2), 0.3, 1.4, 0.7, 0.1};
  std::vector<Vec3> curve;
  for (int k = 0; k < 20000; ++k) {
    const double th = 2 * kPi * k / 20000;
    curve.push_back(ring.center + 1.4 * std::cos(th) * Vec3(std::cos(0.3), std::sin(0.3), 0) +
                    0.7 * std::sin(th) * Vec3::UnitZ());
  }
  for (int i = 0; i < 300; ++i) {
    const Vec3 p = testing::random_point(rng, ring.bounds().expanded(1.0));
    double best = 1e9;
    for (const auto& q : curve) best = std::min(best, (p - q).norm());
    EXPECT_NEAR(ring.signed_distance(p), best - 0.1, 5e-4);
  }
  const Box box{Vec3(1, 1, 1), Vec3(1, 0.5, 0.25), 0.4};
  EXPECT_NEAR(box.signed_distance(Vec3(1, 1, 1)), -0.25, 1e-12);
  EXPECT_NEAR(box.signed_distance(Vec3(1, 1, 2.25)), 1.0, 1e-12);
}

TEST(Ellipse, DistanceEqualsBruteForce) {
  Rng rng(7);
  for (int i = 0; i < 300; ++i) {
    const double a = rng.uniform(0.2, 3), b = rng.uniform(0.2, 3);
    const double x = rng.uniform(-4, 4), y = rng.uniform(-4, 4);
    double best = 1e9;
    for (int k = 0; k < 40000; ++k) {
      const double th = 2 * kPi * k / 40000;
      best = std::min(best, std::hypot(x - a * std::cos(th), y - b * std::sin(th)));
    }
    EXPECT_NEAR(distance_to_ellipse(a, b, x, y), best, 1e-6 * (a + b) + 1e-7);
  }
  EXPECT_NEAR(distance_to_ellipse(2, 1, 0, 0), 1.0, 1e-12);  // centre
  EXPECT_NEAR(distance_to_ellipse(2, 2, 3, 0), 1.0, 1e-12);  // circle on an axis
}

TEST(Obstacles, BoundsContainTheSolidAndValidationNamesTheProblem) {
  const Cylinder c{Vec3(0, 0, 0), Vec3(1, 2, 3), 0.5};
  const Aabb b = c.bounds();
  Rng rng(8);
  for (int i = 0; i < 5000; ++i) {
    const Vec3 p = testing::random_point(rng, b.expanded(1.0));
    if (c.signed_distance(p) <= 0) EXPECT_TRUE(b.expanded(1e-12).contains(p));
  }
  EXPECT_THROW(validate(Obstacle{Cylinder{Vec3::Zero(), Vec3::Zero(), 1}}), Error);
  EXPECT_THROW(validate(Obstacle{Cylinder{Vec3::Zero(), Vec3::UnitZ(), -1}}), Error);
  EXPECT_THROW(validate(Obstacle{Ring{Vec3(0, 0, std::nan("")), 0, 1, 1, 0.1}}), Error);
  EXPECT_THROW(validate(Obstacle{Box{Vec3::Zero(), Vec3(1, 0, 1), 0}}), Error);
}

}  // namespace
}  // namespace saga::world
