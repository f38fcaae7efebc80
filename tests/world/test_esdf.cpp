#include <gtest/gtest.h>

#include "support/temp_dir.hpp"

#include <filesystem>
#include <fstream>

#include "saga/core/error.hpp"
#include "saga/core/random.hpp"
#include "saga/world/esdf.hpp"
#include "saga/world/geometric_world.hpp"
#include "support/random_maps.hpp"

namespace saga::world {
namespace {

using saga::testing::temp_dir;

EsdfConfig coarse() {
  EsdfConfig c;
  c.resolution_m = 0.25;
  return c;
}

TEST(Esdf, EqualsExactDistanceAtNodes) {
  const GeometricWorld w(testing::mixed_map(1));
  const EsdfGrid g = EsdfGrid::build(w, coarse());
  EXPECT_EQ(g.origin(), Vec3(-11, -7, -0.5));
  for (int k = 0; k < g.dims().z(); ++k)
    for (int j = 0; j < g.dims().y(); ++j)
      for (int i = 0; i < g.dims().x(); ++i) {
        ASSERT_EQ(g.at(i, j, k), static_cast<float>(w.distance_brute_force(g.node(i, j, k))));
      }
}

TEST(Esdf, TrilinearInterpolationAndGradient) {
  const GeometricWorld w(testing::mixed_map(2));
  const EsdfGrid g = EsdfGrid::build(w, coarse());
  Rng rng(3);
  for (int t = 0; t < 2000; ++t) {
    const Vec3 p = testing::random_point(rng, w.bounds());
    // Hand-computed trilinear value from the eight surrounding nodes.
    const Vec3 q = (p - g.origin()) / g.resolution();
    const int i = static_cast<int>(q.x()), j = static_cast<int>(q.y()), k = static_cast<int>(q.z());
    const double fx = q.x() - i, fy = q.y() - j, fz = q.z() - k;
    double v = 0;
    for (int c = 0; c < 8; ++c) {
      const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
      v += g.at(i + dx, j + dy, k + dz) * (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy) * (dz ? fz : 1 - fz);
    }
    const DistanceSample s = g.sample(p);
    EXPECT_NEAR(s.distance, v, 1e-9);
    // The interpolant is linear along each axis inside a cell: central differences are exact.
    for (int a = 0; a < 3; ++a) {
      const double h = 1e-6;
      Vec3 e = Vec3::Zero();
      e(a) = h;
      const double frac = q(a) - std::floor(q(a));
      if (frac < 1e-4 || frac > 1 - 1e-4) continue;
      const double fd = (g.sample(p + e).distance - g.sample(p - e).distance) / (2 * h);
      EXPECT_NEAR(s.gradient(a), fd, 1e-5);
    }
  }
  // At a node the sample is the node value.
  EXPECT_NEAR(g.sample(g.node(3, 4, 5)).distance, g.at(3, 4, 5), 1e-12);
}

TEST(Esdf, GroundOnlyHasUnitVerticalGradient) {
  MapSpec m;
  m.bounds = {Vec3(0, 0, 0), Vec3(2, 2, 2)};
  m.start = Vec3(0.5, 0.5, 1);
  m.goal = Vec3(1.5, 1.5, 1);
  const GeometricWorld w(m);
  EsdfConfig c;
  c.resolution_m = 0.1;
  const EsdfGrid g = EsdfGrid::build(w, c);
  const DistanceSample s = g.sample(Vec3(1.03, 0.77, 1.234));
  EXPECT_NEAR(s.distance, 1.234, 1e-6);
  EXPECT_NEAR(s.gradient.z(), 1.0, 1e-5);
  EXPECT_NEAR(s.gradient.x(), 0.0, 1e-6);
}

TEST(Esdf, FileRoundTripAndBadFiles) {
  const std::string dir = temp_dir();
  const GeometricWorld w(testing::mixed_map(3));
  const EsdfGrid g = EsdfGrid::build(w, coarse());
  g.save(dir + "/g.esdf");
  const EsdfGrid back = EsdfGrid::load(dir + "/g.esdf");
  EXPECT_EQ(back.dims(), g.dims());
  EXPECT_EQ(back.origin(), g.origin());
  EXPECT_EQ(back.resolution(), g.resolution());
  EXPECT_EQ(back.data(), g.data());
  auto message = [&](const std::string& path) {
    try {
      EsdfGrid::load(path);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("<no error>");
  };
  std::ifstream in(dir + "/g.esdf", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(dir + "/cut.esdf", std::ios::binary) << bytes.substr(0, bytes.size() - 10);
  EXPECT_NE(message(dir + "/cut.esdf").find("truncated"), std::string::npos);
  std::ofstream(dir + "/short.esdf", std::ios::binary) << bytes.substr(0, 20);
  EXPECT_NE(message(dir + "/short.esdf").find("header"), std::string::npos);
  std::string bad = bytes;
  bad[0] = 'X';
  std::ofstream(dir + "/magic.esdf", std::ios::binary) << bad;
  EXPECT_NE(message(dir + "/magic.esdf").find("magic"), std::string::npos);
  std::string v = bytes;
  v[8] = 7;
  std::ofstream(dir + "/ver.esdf", std::ios::binary) << v;
  EXPECT_NE(message(dir + "/ver.esdf").find("version 7"), std::string::npos);
  EXPECT_NE(message(dir + "/none.esdf").find("cannot be opened"), std::string::npos);
}

}  // namespace
}  // namespace saga::world
