#include <gtest/gtest.h>

#include <limits>
#include <memory>

#include "saga/core/error.hpp"
#include "saga/plan/flight_stack.hpp"
#include "support/error_message.hpp"

namespace saga::plan {
namespace {

// No candidates: the stack's wrappers are what is under test.
class ScriptedPlanner final : public Planner {
 public:
  PlanResult plan(const PlanRequest&) override { return {}; }
  std::string name() const override { return "scripted"; }
};

TEST(FlightStack, WrapsTheCheckWhenAskedOrEnabledAndTheArrivalUnlessDisabled) {
  const auto scripted = [] { return std::make_unique<ScriptedPlanner>(); };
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
  for (const std::string bad : {"", "+check", "saga+chek", "saga+check+check", "expert+oracle"})
    EXPECT_NE(saga::testing::error_message([&] { PlannerSpec::parse(bad); }).find("planner name"), std::string::npos)
        << bad;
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
