#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>

#include "saga/core/error.hpp"
#include "saga/core/random.hpp"
#include "saga/plan/speed_scale.hpp"
#include "saga/plan/stack/flight_planner.hpp"
#include "saga/plan/stack/flight_stack.hpp"
#include "saga/plan/stack/planner_registry.hpp"
#include "support/error_message.hpp"
#include "support/temp_dir.hpp"
#include "support/stub_planners.hpp"

namespace saga::plan {
namespace {

TEST(FlightStack, WrapsTheCheckWhenAskedOrEnabledAndTheArrivalUnlessDisabled) {
  const auto scripted = [] { return std::make_unique<testing::ScriptedPlanner>(); };
  const auto stack = [](const std::string& yaml) { return read_flight_stack_config(Config::from_string(yaml, "t.yaml")); };
  const FlightStackConfig plain = stack("arrival: {enabled: false}");
  // Off by default (the paper's selection), and nothing else asked: the base as it is.
  auto base = scripted();
  Planner* raw = base.get();
  EXPECT_EQ(wrap_flight_stack(std::move(base), false, plain, 4.0).get(), raw);
  EXPECT_EQ(wrap_flight_stack(scripted(), true, plain, 4.0)->name(), "scripted+check");
  EXPECT_EQ(wrap_flight_stack(scripted(), false, stack("check: {enabled: true}\narrival: {enabled: false}"), 4.0)->name(),
            "scripted+check");
  // The arrival stop keeps the name; it is on by default.
  auto arriving = wrap_flight_stack(scripted(), false, read_flight_stack_config(Config()), 4.0);
  EXPECT_NE(dynamic_cast<ArrivalPlanner*>(arriving.get()), nullptr);
  EXPECT_EQ(arriving->name(), "scripted");
  EXPECT_THROW(wrap_flight_stack(scripted(), true, plain, -1.0), Error);
  EXPECT_NE(saga::testing::error_message([&] { stack("check: {clearance_m: -1}"); }).find("check.clearance_m"),
            std::string::npos);
}

TEST(DepthFilter, AnIsolatedReturnGoesAndASurfaceStaysAgainstBruteForce) {
  // Seeded random frames: a wall at 5 m with random holes, a post at 1 m, random speckles at
  // random depths. Each pixel against its own count of neighbours on its surface.
  DepthFilterOptions o;
  o.enabled = true;
  o.median_radius = 0;  // the speckle pass alone
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    Rng rng(seed);
    world::DepthImage d;
    d.width = 40;
    d.height = 24;
    d.depth.assign(40 * 24, 5.0f);
    for (int v = 0; v < 24; ++v)
      for (int u = 10; u < 14; ++u) d.depth[static_cast<size_t>(v) * 40 + u] = 1.0f;
    for (float& z : d.depth) {
      const double r = rng.uniform();
      if (r < 0.1) z = world::DepthImage::kNoHit;
      else if (r < 0.15) z = static_cast<float>(rng.uniform(0.2, 5.0));
    }
    o.min_support = 1 + static_cast<int>(seed % 4);
    const world::DepthImage f = filter_speckles(d, o);
    for (int v = 0; v < 24; ++v)
      for (int u = 0; u < 40; ++u) {
        const float z = d.at(u, v);
        int support = 0;
        for (int y = std::max(0, v - 1); y <= std::min(23, v + 1); ++y)
          for (int x = std::max(0, u - 1); x <= std::min(39, u + 1); ++x)
            if ((x != u || y != v) && world::DepthImage::is_hit(d.at(x, y)) && std::abs(d.at(x, y) - z) <= 0.3f * z)
              ++support;
        const bool keep = world::DepthImage::is_hit(z) && support >= o.min_support;
        ASSERT_EQ(f.at(u, v), keep ? z : world::DepthImage::kNoHit) << seed << " " << u << "," << v;
      }
  }
  // A lone speckle in front of a wall goes; the wall, the corners and a 2 px post stay (the default
  // support of 2: a 1 px pole's pixels have their two vertical neighbours).
  o.min_support = 2;
  world::DepthImage d;
  d.width = 20;
  d.height = 10;
  d.depth.assign(200, 5.0f);
  d.depth[5 * 20 + 7] = 0.5f;
  for (int v = 0; v < 10; ++v) d.depth[static_cast<size_t>(v) * 20 + 15] = d.depth[static_cast<size_t>(v) * 20 + 16] = 1.0f;
  const world::DepthImage f = filter_speckles(d, o);
  EXPECT_EQ(f.at(7, 5), world::DepthImage::kNoHit);
  for (int v = 0; v < 10; ++v) EXPECT_EQ(f.at(15, v), 1.0f);
  EXPECT_EQ(f.at(0, 0), 5.0f);
  // In the stack: the planner sees the filtered frame, outermost.
  const FlightStackConfig stack = read_flight_stack_config(
      Config::from_string("depth_filter: {enabled: true, median_radius: 0}\narrival: {enabled: false}", "t.yaml"));
  auto rec = std::make_unique<testing::FrameRecorder>();
  testing::FrameRecorder* seen = rec.get();
  auto wrapped = wrap_flight_stack(std::move(rec), false, stack, 4.0);
  EXPECT_NE(dynamic_cast<DepthFilterPlanner*>(wrapped.get()), nullptr);
  EXPECT_EQ(wrapped->name(), "recording");
  PlanRequest req;
  req.depth = &d;
  wrapped->plan(req);
  EXPECT_EQ(seen->seen.depth, f.depth);
  const DepthFilterOptions file =
      read_depth_filter_options(Config::load(std::string(SAGA_TEST_CONFIG_DIR) + "/default.yaml"));
  const DepthFilterOptions built;
  EXPECT_EQ(file.enabled, built.enabled);
  EXPECT_EQ(file.min_support, built.min_support);
  EXPECT_EQ(file.tolerance, built.tolerance);
  EXPECT_EQ(file.median_radius, built.median_radius);
  EXPECT_NE(saga::testing::error_message([] {
              read_flight_stack_config(Config::from_string("depth_filter: {min_support: 9}", "t.yaml"));
            }).find("depth_filter.min_support must be in [1, 8]"),
            std::string::npos);
}

TEST(DepthFilter, TheMedianPassAveragesASurfaceDownAndKeepsItsEdges) {
  // A wall at 5 m with sigma 0.5 m of noise, a noiseless post at 1 m in columns 20-25.
  Rng rng(3);
  world::DepthImage d;
  d.width = 60;
  d.height = 40;
  d.depth.resize(60 * 40);
  for (int v = 0; v < 40; ++v)
    for (int u = 0; u < 60; ++u)
      d.depth[static_cast<size_t>(v) * 60 + u] = (u >= 20 && u < 26) ? 1.0f : static_cast<float>(5.0 + rng.normal(0, 0.5));
  DepthFilterOptions o;
  o.median_radius = 2;
  const world::DepthImage f = filter_speckles(d, o);
  double before = 0, after = 0;
  int n = 0, kept = 0;
  for (int v = 2; v < 38; ++v)
    for (int u = 30; u < 58; ++u, ++n) {
      before += std::pow(d.at(u, v) - 5.0, 2);
      if (!world::DepthImage::is_hit(f.at(u, v))) continue;  // the speckle pass's: a pixel 3 sigma off
      after += std::pow(f.at(u, v) - 5.0, 2);
      ++kept;
    }
  EXPECT_GT(kept, 0.99 * n);
  // The median of ~25 Gaussian samples: sigma about 1.25 / 5 of one (0.13 m); neighbouring windows overlap.
  EXPECT_NEAR(std::sqrt(before / n), 0.5, 0.05);
  EXPECT_LT(std::sqrt(after / kept), 0.2);
  for (int v = 0; v < 40; ++v) {
    for (int u = 20; u < 26; ++u) EXPECT_EQ(f.at(u, v), 1.0f);  // the post's edges where they were
    EXPECT_GT(f.at(19, v), 3.0f);
    EXPECT_GT(f.at(26, v), 3.0f);
  }
  // One pixel against its window by hand (over what the speckle pass kept).
  o.median_radius = 0;
  const world::DepthImage k = filter_speckles(d, o);
  std::vector<float> w;
  ASSERT_TRUE(world::DepthImage::is_hit(k.at(40, 10)));
  for (int y = 8; y <= 12; ++y)
    for (int x = 38; x <= 42; ++x)
      if (world::DepthImage::is_hit(k.at(x, y)) && std::abs(k.at(x, y) - k.at(40, 10)) <= 0.3f * k.at(40, 10))
        w.push_back(k.at(x, y));
  std::nth_element(w.begin(), w.begin() + static_cast<std::ptrdiff_t>(w.size() / 2), w.end());
  EXPECT_EQ(f.at(40, 10), w[w.size() / 2]);
}

TEST(FlightStack, PlannerNamesParseToABaseAndTheirSuffixesInEitherOrder) {
  const PlannerSpec plain = PlannerSpec::parse("saga");
  EXPECT_EQ(plain.base, "saga");
  EXPECT_FALSE(plain.check || plain.oracle || plain.is_model_file());
  EXPECT_EQ(plain.model_path("models"), "models/saga.pt");
  for (const std::string name : {"yopo+oracle+check", "yopo+check+oracle"}) {
    const PlannerSpec s = PlannerSpec::parse(name);
    EXPECT_EQ(s.base, "yopo") << name;
    EXPECT_TRUE(s.check && s.oracle) << name;
  }
  EXPECT_TRUE(PlannerSpec::parse("expert+check").is_expert());
  EXPECT_EQ(PlannerSpec::parse("runs/a/model.pt+check").model_path("models"), "runs/a/model.pt");
  for (const std::string bad : {"", "+check", "saga+chek", "saga+check+check", "onnx:"})
    EXPECT_NE(saga::testing::error_message([&] { PlannerSpec::parse(bad); }).find("planner name"), std::string::npos)
        << bad;
  EXPECT_EQ(PlannerSpec::parse("yopo+check+guide+oracle").name(), "yopo+oracle+guide+check");
}

// The registry: every base name this build has, what composes with it, and a name nothing has
// refused with the known names and the nearest of them.
TEST(PlannerRegistry, KnowsEveryBaseAndRefusesWhatDoesNotComposeOrExist) {
  const PlannerRegistry& r = builtin_planners();
  EXPECT_EQ(r.entry(PlannerSpec::parse("ego-planner+check")).name, "ego-planner");
  EXPECT_EQ(r.entry(PlannerSpec::parse("onnx:out/a.onnx")).name, "onnx:");
  EXPECT_EQ(r.entry(PlannerSpec::parse("saga+guide")).name, "");  // a model name
  EXPECT_EQ(r.entry(PlannerSpec::parse("runs/a/model.pt")).name, "");
  const auto refusal = [&](const std::string& name) {
    return saga::testing::error_message([&] { r.check(PlannerSpec::parse(name)); });
  };
  EXPECT_NE(refusal("expert+oracle").find("ranks on the true map already"), std::string::npos);
  EXPECT_NE(refusal("fast-planner+oracle").find("a network's candidates"), std::string::npos);
  EXPECT_NE(refusal("ego-planner+guide").find("own map"), std::string::npos);
  for (const std::string ok : {"expert+guide+check", "saga+oracle+guide+check", "onnx:x.onnx+oracle", "fast-planner+check"})
    EXPECT_EQ(refusal(ok), "") << ok;
  const std::string dir = saga::testing::temp_dir("registry-models");
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/saga.pt") << "x";
  std::ofstream(dir + "/yopo.pt") << "x";
  const std::vector<std::string> known = r.known_names(dir);
  for (const std::string name : {"expert", "ego-planner", "fast-planner", "onnx:FILE", "saga", "yopo"})
    EXPECT_NE(std::find(known.begin(), known.end(), name), known.end()) << name;
  EXPECT_EQ(closest_name("sagaa", known), "saga");
  EXPECT_EQ(closest_name("fast-plannr", known), "fast-planner");
  EXPECT_EQ(closest_name("zzzzzz", known), "");
  FlightStackConfig c = read_flight_stack_config(Config::from_string("{}", "t.yaml"));
  c.models_dir = dir;
  const std::string unknown = saga::testing::error_message([&] { make_flight_planner("sagaa+check", c, 4.0); });
  for (const std::string part : {"'sagaa' is not known", "did you mean 'saga'", "fast-planner", "onnx:FILE", "--models-dir"})
    EXPECT_NE(unknown.find(part), std::string::npos) << part << " in: " << unknown;
}

TEST(SpeedScale, TrainingLimitsScaledToTheFlightSpeed) {
  const MotionLimits trained;  // 6 m/s, 6 m/s^2
  const SpeedScale at4 = SpeedScale::of(trained, 4.0);
  EXPECT_DOUBLE_EQ(at4.ratio, 4.0 / 6.0);
  EXPECT_DOUBLE_EQ(at4.limits.max_speed_mps, 4.0);
  EXPECT_DOUBLE_EQ(at4.limits.max_accel_mps2, trained.max_accel_mps2 * (4.0 / 6.0) * (4.0 / 6.0));
  EXPECT_DOUBLE_EQ(SpeedScale::of(trained, 0.0).limits.max_speed_mps, trained.max_speed_mps);  // 0: the training speed
  EXPECT_THROW(SpeedScale::of(trained, -1.0), Error);
  EXPECT_THROW(SpeedScale::of(trained, std::numeric_limits<double>::quiet_NaN()), Error);
}

}  // namespace
}  // namespace saga::plan
