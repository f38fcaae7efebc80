#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "saga/core/config.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/esdf.hpp"
#include "saga/world/generators.hpp"
#include "support/error_message.hpp"

namespace saga {
namespace {

const std::string kDefaults = std::string(SAGA_TEST_CONFIG_DIR) + "/default.yaml";

TEST(Config, DefaultFileEqualsBuiltInDefaults) {
  const Config file = Config::load(kDefaults);
  const Config none;
  const LatticeConfig a = read_lattice(file), b = read_lattice(none);
  EXPECT_EQ(a.rows, b.rows);
  EXPECT_EQ(a.cols, b.cols);
  EXPECT_EQ(a.yaw_span_deg, b.yaw_span_deg);
  EXPECT_EQ(a.pitch_span_deg, b.pitch_span_deg);
  EXPECT_EQ(a.refine_yaw_deg, b.refine_yaw_deg);
  EXPECT_EQ(a.refine_pitch_deg, b.refine_pitch_deg);
  EXPECT_EQ(a.radius_m, b.radius_m);
  EXPECT_EQ(read_motion_limits(file).max_speed_mps, read_motion_limits(none).max_speed_mps);
  EXPECT_EQ(read_motion_limits(file).max_accel_mps2, read_motion_limits(none).max_accel_mps2);
  const auto ca = world::read_camera(file), cb = world::read_camera(none);
  EXPECT_EQ(ca.intrinsics.width, cb.intrinsics.width);
  EXPECT_EQ(ca.intrinsics.height, cb.intrinsics.height);
  EXPECT_EQ(ca.intrinsics.hfov_deg, cb.intrinsics.hfov_deg);
  EXPECT_EQ(ca.max_range_m, cb.max_range_m);
  EXPECT_EQ(ca.noise.sigma_per_m2, cb.noise.sigma_per_m2);
  EXPECT_EQ(world::read_esdf(file).resolution_m, world::read_esdf(none).resolution_m);
  // Generated maps are the same with the file and with the built-in defaults.
  for (const auto& g : world::generator_names()) {
    const auto ma = world::generate_map(g, file, 3), mb = world::generate_map(g, none, 3);
    ASSERT_EQ(ma.obstacles.size(), mb.obstacles.size()) << g;
    EXPECT_EQ(ma.start, mb.start) << g;
  }
}

TEST(Config, OverridesReplaceValues) {
  Config c = Config::load(kDefaults);
  c.set("lattice.radius_m=4");
  c.set("camera.noise.enabled=true");
  c.set("camera.offset_body=[0.1, 0, 0.05]");
  EXPECT_EQ(read_lattice(c).radius_m, 4.0);
  const auto cam = world::read_camera(c);
  EXPECT_TRUE(cam.noise.enabled);
  EXPECT_EQ(cam.offset_body.x(), 0.1);
  Config empty;
  empty.set("pillars.density_per_m2=0.05");
  EXPECT_EQ(world::read_pillars(empty.section("pillars"), "p").density_per_m2, 0.05);
}

TEST(Config, BadInputNamesTheProblem) {
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("<no error>");
  };
  EXPECT_NE(message([] { Config::load("/nonexistent/x.yaml"); }).find("/nonexistent/x.yaml"), std::string::npos);
  EXPECT_NE(message([] { Config::from_string("a: [1, 2", "broken.yaml"); }).find("broken.yaml"), std::string::npos);
  EXPECT_NE(message([] { read_lattice(Config::from_string("lattice: {radius: 3}", "t.yaml")); }).find("unknown key 'radius'"),
            std::string::npos);
  EXPECT_NE(message([] { read_lattice(Config::from_string("lattice: {rows: abc}", "t.yaml")); }).find("lattice.rows"),
            std::string::npos);
  EXPECT_NE(message([] { read_lattice(Config::from_string("lattice: {radius_m: -2}", "t.yaml")); }).find("radius_m"),
            std::string::npos);
  EXPECT_NE(message([] { Config c; c.set("novalue"); }).find("section.key=value"), std::string::npos);
  EXPECT_NE(message([] { Config::from_string("- 1\n- 2\n", "list.yaml"); }).find("map"), std::string::npos);
  // Non-finite numbers are refused by key, in files and overrides alike.
  EXPECT_NE(message([] { read_lattice(Config::from_string("lattice: {radius_m: .nan}", "t.yaml")); }).find("lattice.radius_m"),
            std::string::npos);
  EXPECT_NE(message([] {
              Config c;
              c.set("limits.max_speed_mps=.inf");
              read_motion_limits(c);
            }).find("limits.max_speed_mps: inf is not a finite number"),
            std::string::npos);
}

// A misspelled section was once silently ignored: the readers only look up their own.
TEST(Config, UnknownSectionsAreRefusedInFilesAndOverrides) {
  const auto message = [](auto f) { return saga::testing::error_message(f); };
  EXPECT_NE(message([] { Config::from_string("camrea: {width: 320}\n", "typo.yaml"); })
                .find("typo.yaml': unknown section 'camrea' (expected one of: lattice,"),
            std::string::npos);
  EXPECT_NE(message([] { Config c; c.set("camrea.width=320"); }).find("unknown section 'camrea'"), std::string::npos);
  EXPECT_NE(message([] { Config c; c.set("camera=3"); }).find("must name a key inside the section"), std::string::npos);
  EXPECT_NO_THROW(Config().set("camera.width=320"));
}

// The list of sections is the top level of configs/default.yaml, so that neither drifts.
TEST(Config, KnownSectionsAreTheDefaultFilesSections) {
  const Config defaults = Config::load(std::string(SAGA_TEST_CONFIG_DIR) + "/default.yaml");
  const YAML::Node root = YAML::Load(defaults.dump());
  std::vector<std::string> in_file;
  for (const auto& kv : root) in_file.push_back(kv.first.as<std::string>());
  std::vector<std::string> known = Config::sections();
  std::sort(in_file.begin(), in_file.end());
  std::sort(known.begin(), known.end());
  EXPECT_EQ(in_file, known);
}

// yaml-cpp keeps the first of a key given twice; saga refuses it, at any depth, naming the path.
TEST(Config, DuplicateKeysAreRefusedWithTheirPath) {
  const auto message = [](const std::string& yaml) {
    try {
      Config::from_string(yaml, "dup.yaml");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("camera:\n  width: 3\n  width: 4\n").find("key 'camera.width' is given twice"), std::string::npos);
  EXPECT_NE(message("camera: {width: 3}\ncamera: {height: 4}\n").find("key 'camera' is given twice"), std::string::npos);
  EXPECT_NE(message("episode:\n  list: [{a: 1, a: 2}]\n").find("'episode.list[0].a'"), std::string::npos);
  EXPECT_EQ(message("camera:\n  width: 3\n  height: 4\npillars: {width: 3}\n"), "accepted");
  Config c;
  EXPECT_THROW(c.set("camera={width: 1, width: 2}"), Error);
  EXPECT_NO_THROW(c.set("camera.width=160"));
}

}  // namespace
}  // namespace saga
