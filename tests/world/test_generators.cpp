#include <gtest/gtest.h>

#include "saga/core/error.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"
#include "saga/world/map_io.hpp"
#include "support/error_message.hpp"

namespace saga::world {
namespace {

TEST(Pillars, FollowTheBenchmarkProtocol) {
  for (std::uint64_t seed : {1, 2, 3, 1000}) {
    const MapSpec m = generate_pillars({}, seed);
    // 0.0625 per m^2 over 80 x 40 m, then over the 10 m band around it (100 x 60 - 80 x 40 m^2).
    ASSERT_EQ(m.obstacles.size(), 200u + 175u);
    PillarsConfig bare;
    bare.surround_m = 0.0;
    const MapSpec inner = generate_pillars(bare, seed);
    ASSERT_EQ(inner.obstacles.size(), 200u);
    for (size_t i = 0; i < m.obstacles.size(); ++i) {
      const Vec3 c = std::get<Cylinder>(m.obstacles[i]).base;
      const bool inside = c.x() >= -40 && c.x() <= 40 && c.y() >= -20 && c.y() <= 20;
      if (i < 200) {  // the region's own pillars, the same with or without the band
        EXPECT_TRUE(inside);
        EXPECT_EQ(c, std::get<Cylinder>(inner.obstacles[i]).base);
      } else {
        EXPECT_FALSE(inside);
        EXPECT_LE(std::abs(c.x()), 50.0);
        EXPECT_LE(std::abs(c.y()), 30.0);
      }
    }
    EXPECT_EQ(m.start.x(), -35);
    EXPECT_EQ(m.goal.x(), 35);
    EXPECT_EQ(m.start.z(), 1.5);
    EXPECT_LE(std::abs(m.start.y()), 15);
    std::vector<const Cylinder*> ps;
    for (const auto& o : m.obstacles) ps.push_back(&std::get<Cylinder>(o));
    for (size_t i = 0; i < ps.size(); ++i) {
      const Cylinder& p = *ps[i];
      EXPECT_EQ(p.base.z(), 0.0);
      EXPECT_GT(p.top.z(), 6.0);
      EXPECT_GE(2 * p.radius, 0.25);
      EXPECT_LE(2 * p.radius, 1.05);
      EXPECT_GE(p.signed_distance(m.start), 2.0);
      EXPECT_GE(p.signed_distance(m.goal), 2.0);
      for (size_t j = i + 1; j < ps.size(); ++j)
        EXPECT_GE((p.base - ps[j]->base).head<2>().norm(), 1.2);
    }
  }
}

TEST(Generators, SameSeedSameBytesOtherSeedOtherMap) {
  const Config config;
  for (const auto& g : generator_names()) {
    const std::string a = map_to_yaml(generate_map(g, config, 11));
    const std::string b = map_to_yaml(generate_map(g, config, 11));
    const std::string c = map_to_yaml(generate_map(g, config, 12));
    EXPECT_EQ(a, b) << g;
    EXPECT_NE(a, c) << g;
  }
}

TEST(Generators, EveryKindKeepsStartAndGoalClear) {
  const Config config;
  for (const auto& g : generator_names()) {
    const MapSpec m = generate_map(g, config, 5);
    const GeometricWorld w(m);
    EXPECT_GT(m.obstacles.size(), 10u) << g;
    // Distance includes the ground at 1.5 m, so clearance from obstacles is at least min(2, 1.5).
    EXPECT_GE(w.distance(m.start), 1.5 - 1e-12) << g;
    EXPECT_GE(w.distance(m.goal), 1.5 - 1e-12) << g;
  }
  const MapSpec rings = generate_map("pillars+rings", config, 5);
  int n_rings = 0;
  for (const auto& o : rings.obstacles) n_rings += std::holds_alternative<Ring>(o);
  EXPECT_EQ(n_rings, 32);  // 0.01 per m^2
  const MapSpec forest = generate_map("forest", config, 5);
  double max_tilt = 0;
  for (const auto& o : forest.obstacles) {
    const auto& c = std::get<Cylinder>(o);
    max_tilt = std::max(max_tilt, std::acos((c.top - c.base).normalized().z()));
  }
  EXPECT_GT(rad2deg(max_tilt), 5.0);
  EXPECT_LE(rad2deg(max_tilt), 15.0 + 1e-9);
}

TEST(Generators, ImpossibleRequestsFailWithAReason) {
  PillarsConfig c;
  c.density_per_m2 = 2.0;  // 6400 pillars 1.2 m apart in 3200 m^2
  try {
    generate_pillars(c, 1);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot fit"), std::string::npos) << e.what();
  }
  c.density_per_m2 = 0.6;  // below the packing bound, beyond what random placement reaches
  c.max_attempts_per_pillar = 20;
  try {
    generate_pillars(c, 1);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("placed only"), std::string::npos) << e.what();
  }
  c = {};
  c.diameter_min = -1;
  EXPECT_THROW(generate_pillars(c, 1), Error);
  c = {};
  c.x_max = c.x_min;
  EXPECT_THROW(generate_pillars(c, 1), Error);
  WallsConfig w;
  w.count = 5000;
  w.max_attempts_per_wall = 2;
  EXPECT_THROW(generate_walls(w, 1), Error);
  try {
    generate_map("maze", Config(), 1);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("pillars+rings"), std::string::npos);
  }
}

}  // namespace
}  // namespace saga::world

namespace saga::world {
namespace {

// Once: a density of 1e30 overflowed int, a wide surround band had no packing
// limit (millions of pillars, a hang), a region of 1e300 m overflowed the spacing grid's cells.
TEST(Generators, AbsurdSizesAreRefusedBeforeTheyOverflowOrHang) {
  const auto message = [](const PillarsConfig& c) { return saga::testing::error_message([&] { generate_pillars(c, 1); }); };
  PillarsConfig c;
  c.density_per_m2 = 1e30;
  EXPECT_NE(message(c).find("asks for"), std::string::npos) << message(c);
  c = {};
  c.min_center_spacing = 0.0;
  c.density_per_m2 = 0.5;
  c.surround_m = 1e5;  // the band alone would need 2e10 pillars
  EXPECT_NE(message(c).find("pillars of the surrounding band"), std::string::npos) << message(c);
  c = {};
  c.x_max = 1e300;
  EXPECT_NE(message(c).find("beyond"), std::string::npos) << message(c);
  ForestConfig f;
  f.density_per_m2 = 1e12;
  EXPECT_NE(saga::testing::error_message([&] { generate_forest(f, 1); }).find("asks for"), std::string::npos);
}

}  // namespace
}  // namespace saga::world
