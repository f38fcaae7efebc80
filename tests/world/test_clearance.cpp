#include <gtest/gtest.h>

#include <cmath>

#include "saga/core/error.hpp"
#include "saga/world/clearance.hpp"
#include "saga/world/generators.hpp"

namespace saga::world {
namespace {

MapSpec one_pillar(double radius) {
  MapSpec m;
  m.bounds = {Vec3(-4, -4, 0), Vec3(4, 4, 6)};
  m.ground = true;  // left out by the statistic
  m.obstacles.push_back(Cylinder{Vec3(0, 0, 0), Vec3(0, 0, 8), radius});
  return m;
}

TEST(Clearance, OnePillarMatchesTheAreaIntegral) {
  // Mean of (rho - r) over the part of the 8 x 8 m square farther than r + f from the axis,
  // by a fine midpoint rule: the Monte Carlo figure must agree within its sampling error.
  const double r = 0.5, f = 0.25;
  double sum = 0, area = 0;
  const int n = 1600;
  const double h = 8.0 / n;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double rho = std::hypot(-4 + (i + 0.5) * h, -4 + (j + 0.5) * h);
      if (rho - r > f) sum += (rho - r) * h * h, area += h * h;
    }
  const ClearanceStats s = clearance_at_height(one_pillar(r), 1.5, 200000, 3, f);
  EXPECT_EQ(s.samples, 200000);
  EXPECT_NEAR(static_cast<double>(s.free) / s.samples, area / 64.0, 0.005);
  EXPECT_NEAR(s.mean_m, sum / area, 0.01);  // the ground (1.5 m below) would pull it under 1.5
  EXPECT_GT(s.mean_m, 2.0);
  EXPECT_GT(s.median_m, 0.0);
}

TEST(Clearance, SeededAndFallsWithDensity) {
  PillarsConfig sparse, dense;
  sparse.density_per_m2 = 0.03;
  dense.density_per_m2 = 0.125;
  const MapSpec a = generate_pillars(sparse, 11), b = generate_pillars(dense, 11);
  const ClearanceStats s1 = clearance_at_height(a, 1.5, 5000, 1, 0.25), s2 = clearance_at_height(a, 1.5, 5000, 1, 0.25);
  EXPECT_EQ(s1.mean_m, s2.mean_m);
  EXPECT_GT(s1.mean_m, clearance_at_height(b, 1.5, 5000, 1, 0.25).mean_m + 0.5);
}

TEST(Clearance, BadArgumentsAreErrors) {
  EXPECT_THROW(clearance_at_height(one_pillar(0.5), 1.5, 0, 1, 0.25), Error);
  EXPECT_THROW(clearance_at_height(one_pillar(0.5), std::nan(""), 10, 1, 0.25), Error);
  EXPECT_THROW(clearance_at_height(one_pillar(0.5), 1.5, 10, 1, -1.0), Error);
}

}  // namespace
}  // namespace saga::world
