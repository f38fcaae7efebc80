// The episode's configuration (saga/sim/episode.hpp): the flight's keys (plan::FlightConfig) and
// the simulator's own read from one section.
#include <gtest/gtest.h>

#include <string>

#include "saga/core/config.hpp"
#include "saga/core/error.hpp"
#include "saga/sim/episode.hpp"

namespace saga::sim {
namespace {

// The episode reads the flight's keys (plan::read_flight_config) and its own from one section, and
// still refuses a key neither knows.
TEST(EpisodeConfig, ReadsTheFlightAndItsOwnKeysAndRefusesUnknownOnes) {
  const EpisodeConfig c = read_episode_config(Config::from_string(
      "episode: {max_speed_mps: 6, yaw_policy: blend, plan_from: odometry, goal_radius_m: 2.5, timeout_factor: 4}",
      "test.yaml"));
  EXPECT_EQ(c.max_speed_mps, 6.0);
  EXPECT_EQ(c.yaw.policy, plan::YawPolicy::kBlend);
  EXPECT_EQ(c.start.from, plan::PlanFrom::kOdometry);
  EXPECT_EQ(c.goal_radius_m, 2.5);
  EXPECT_EQ(c.timeout_factor, 4.0);
  std::string message;
  try {
    read_episode_config(Config::from_string("episode: {max_sped_mps: 6}", "test.yaml"));
  } catch (const Error& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("unknown key 'max_sped_mps'"), std::string::npos) << message;
  EXPECT_NE(message.find("max_speed_mps"), std::string::npos) << message;  // the flight's keys among those expected
}

}  // namespace
}  // namespace saga::sim
