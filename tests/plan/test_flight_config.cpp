// The flight's configuration (saga/plan/flight/flight_config.hpp): what a vehicle reads of section
// episode, apart from the simulator's keys, and how the simulator reads it on top.
#include <gtest/gtest.h>

#include <string>

#include "saga/core/config.hpp"
#include "saga/plan/flight/flight_config.hpp"
#include "support/error_message.hpp"

namespace saga::plan {
namespace {

Config with(const std::string& yaml) { return Config::from_string(yaml, "test.yaml"); }

TEST(FlightConfig, ReadsTheFlightKeysAndLeavesTheSimulatorsAlone) {
  const FlightConfig f = read_flight_config(with(
      "episode: {max_speed_mps: 6, camera_rate_hz: 15, control_rate_hz: 100, plan_from: odometry,\n"
      "  reanchor_position_m: 0.7, reanchor_velocity_mps: 1.5, yaw_policy: blend, yaw_rate_limit_rps: 2,\n"
      "  goal_yaw_weight: 0.25, max_yaw_from_velocity_deg: 30, look_until_reached: false,\n"
      "  goal_radius_m: 3, timeout_factor: 2, gust_at_s: 4}"));  // the last three: the simulator's
  EXPECT_EQ(f.max_speed_mps, 6.0);
  EXPECT_EQ(f.camera_rate_hz, 15.0);
  EXPECT_EQ(f.control_rate_hz, 100.0);
  EXPECT_EQ(f.start.from, PlanFrom::kOdometry);
  EXPECT_EQ(f.start.reanchor_position_m, 0.7);
  EXPECT_EQ(f.start.reanchor_velocity_mps, 1.5);
  EXPECT_EQ(f.yaw.policy, YawPolicy::kBlend);
  EXPECT_EQ(f.yaw.rate_limit_rps, 2.0);
  EXPECT_EQ(f.yaw.goal_yaw_weight, 0.25);
  EXPECT_EQ(f.yaw.max_yaw_from_velocity_deg, 30.0);
  EXPECT_FALSE(f.yaw.look_until_reached);
}

TEST(FlightConfig, DefaultFileHoldsTheBuiltInFlight) {
  const FlightConfig f = read_flight_config(Config::load(std::string(SAGA_TEST_CONFIG_DIR) + "/default.yaml")), b;
  EXPECT_EQ(f.max_speed_mps, b.max_speed_mps);
  EXPECT_EQ(f.camera_rate_hz, b.camera_rate_hz);
  EXPECT_EQ(f.control_rate_hz, b.control_rate_hz);
  EXPECT_EQ(f.start.from, b.start.from);
  EXPECT_EQ(f.start.reanchor_position_m, b.start.reanchor_position_m);
  EXPECT_EQ(f.start.reanchor_velocity_mps, b.start.reanchor_velocity_mps);
  EXPECT_EQ(f.yaw.policy, b.yaw.policy);
  EXPECT_EQ(f.yaw.rate_limit_rps, b.yaw.rate_limit_rps);
  EXPECT_EQ(f.yaw.goal_yaw_weight, b.yaw.goal_yaw_weight);
  EXPECT_EQ(f.yaw.max_yaw_from_velocity_deg, b.yaw.max_yaw_from_velocity_deg);
  EXPECT_EQ(f.yaw.look_until_reached, b.yaw.look_until_reached);
}

TEST(FlightConfig, BadValuesAreRefusedByKey) {
  const auto refused = [](const std::string& yaml, const std::string& key) {
    return saga::testing::error_message([&] { read_flight_config(with(yaml)); }).find(key) != std::string::npos;
  };
  EXPECT_TRUE(refused("episode: {max_speed_mps: 0.1}", "episode.max_speed_mps"));
  EXPECT_TRUE(refused("episode: {max_speed_mps: 21}", "episode.max_speed_mps"));
  EXPECT_TRUE(refused("episode: {camera_rate_hz: 0}", "episode.camera_rate_hz"));
  EXPECT_TRUE(refused("episode: {control_rate_hz: 1e9}", "episode.control_rate_hz"));
  EXPECT_TRUE(refused("episode: {max_speed_mps: .nan}", "episode.max_speed_mps"));
  EXPECT_TRUE(refused("episode: {plan_from: somewhere}", "plan_from"));
  EXPECT_TRUE(refused("episode: {yaw_policy: spin}", "yopo"));  // the choices are named
  EXPECT_TRUE(refused("episode: {max_speed_mps: fast}", "episode.max_speed_mps"));
}

}  // namespace
}  // namespace saga::plan
