#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "saga/core/error.hpp"
#include "saga/core/random.hpp"
#include "saga/mapping/local_esdf.hpp"

namespace saga::mapping {
namespace {

TEST(DistanceTransform1d, EqualsBruteForce) {
  Rng rng(3);
  std::vector<int> v;
  std::vector<float> z;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + static_cast<int>(rng.below(40));
    std::vector<float> f(static_cast<size_t>(n)), out(static_cast<size_t>(n));
    for (auto& x : f) x = rng.uniform() < 0.3 ? static_cast<float>(rng.below(50)) : std::numeric_limits<float>::infinity();
    distance_transform_1d(f.data(), out.data(), n, 1, v, z);
    for (int q = 0; q < n; ++q) {
      float best = std::numeric_limits<float>::infinity();
      for (int p = 0; p < n; ++p) best = std::min(best, static_cast<float>((q - p) * (q - p)) + f[static_cast<size_t>(p)]);
      EXPECT_EQ(out[static_cast<size_t>(q)], best) << trial << " " << q;
    }
  }
}

OccupancyMap small_map() {
  OccupancyConfig c;
  c.size_m = Vec3(2.0, 1.6, 1.0);
  c.inflation_m = 0.0;
  OccupancyMap map(c);
  map.move_to(Vec3(0, 0, 0.5));
  return map;
}

TEST(LocalEsdf, SignedDistancesBetweenCellCentresEqualBruteForce) {
  Rng rng(9);
  for (int trial = 0; trial < 5; ++trial) {
    OccupancyMap map = small_map();
    std::vector<Cell> occupied;
    for (int k = 0; k < 12; ++k) {
      const Cell c = map.box_min() + Cell(static_cast<int>(rng.below(20)), static_cast<int>(rng.below(16)),
                                          static_cast<int>(rng.below(10)));
      map.set(c, Occupancy::kOccupied);
      occupied.push_back(c);
    }
    // A solid 3x3x3 block, so that some cells are inside.
    for (int dx = 0; dx < 3; ++dx)
      for (int dy = 0; dy < 3; ++dy)
        for (int dz = 0; dz < 3; ++dz) {
          const Cell c = map.box_min() + Cell(8 + dx, 6 + dy, 3 + dz);
          map.set(c, Occupancy::kOccupied);
          occupied.push_back(c);
        }
    LocalEsdf esdf;
    esdf.compute(map);
    Cell c;
    const Cell lo = map.box_min(), hi = lo + map.dims();
    for (c.x() = lo.x(); c.x() < hi.x(); ++c.x())
      for (c.y() = lo.y(); c.y() < hi.y(); ++c.y())
        for (c.z() = lo.z(); c.z() < hi.z(); ++c.z()) {
          double truth = std::numeric_limits<double>::infinity();
          if (!map.occupied(c)) {
            for (const Cell& o : occupied) truth = std::min(truth, (o - c).cast<double>().norm());
          } else {
            Cell f;
            for (f.x() = lo.x(); f.x() < hi.x(); ++f.x())
              for (f.y() = lo.y(); f.y() < hi.y(); ++f.y())
                for (f.z() = lo.z(); f.z() < hi.z(); ++f.z())
                  if (!map.occupied(f)) truth = std::min(truth, (f - c).cast<double>().norm());
            truth = -truth;
          }
          ASSERT_NEAR(esdf.at(c), truth * 0.1, 1e-5) << c.transpose();
        }
  }
}

TEST(LocalEsdf, TrilinearGradientMatchesFiniteDifferences) {
  OccupancyMap map = small_map();
  map.set(map.cell_of(Vec3(0.2, 0.1, 0.5)), Occupancy::kOccupied);
  map.set(map.cell_of(Vec3(-0.5, -0.3, 0.3)), Occupancy::kOccupied);
  LocalEsdf esdf;
  esdf.compute(map);
  Rng rng(4);
  for (int k = 0; k < 200; ++k) {
    const Vec3 p(rng.uniform(-0.9, 0.9), rng.uniform(-0.7, 0.7), rng.uniform(0.1, 0.9));
    Vec3 g;
    esdf.distance(p, &g);
    for (int a = 0; a < 3; ++a) {
      const double h = 1e-6;
      Vec3 e = Vec3::Zero();
      e(a) = h;
      const double fd = (esdf.distance(p + e) - esdf.distance(p - e)) / (2 * h);
      // Away from the cell-centre planes the field is smooth.
      const double frac = std::abs(std::remainder(p(a) / 0.1 - 0.5, 1.0));
      if (frac > 1e-3) EXPECT_NEAR(g(a), fd, 1e-4) << p.transpose() << " axis " << a;
    }
  }
  // At a centre the value is the cell's; the field is capped where nothing is near.
  const Cell c = map.cell_of(Vec3(0.55, 0.45, 0.75));
  EXPECT_NEAR(esdf.distance(map.centre_of(c)), esdf.at(c), 1e-6);
  OccupancyMap empty = small_map();
  esdf.compute(empty, nullptr, 3.0);
  EXPECT_DOUBLE_EQ(esdf.distance(Vec3(0, 0, 0.5)), 3.0);
  EXPECT_THROW(esdf.distance(Vec3(std::nan(""), 0, 0)), Error);
  const world::Aabb far{Vec3(50, 50, 0), Vec3(60, 60, 1)};
  EXPECT_THROW(esdf.compute(map, &far), Error);
}

}  // namespace
}  // namespace saga::mapping
