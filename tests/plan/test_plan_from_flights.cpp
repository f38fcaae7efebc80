// Where a plan starts, flown: every lattice planner (the networks shipped in models/, the expert,
// the depth check) from exact odometry with the SO3 vehicle, as saga eval flies them.
#include <gtest/gtest.h>

#include <string>

#include "saga/plan/stack/flight_planner.hpp"
#include "saga/sim/episode.hpp"
#include "saga/sim/quadrotor.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"

namespace saga::plan {
namespace {

struct Flight {
  sim::EpisodeOutcome outcome;
  int plans = 0, measured = 0;
};

Flight fly(const std::string& planner, std::uint64_t map_seed, PlanFrom from, double speed) {
  const Config config = Config::load(std::string(SAGA_TEST_CONFIG_DIR) + "/default.yaml");
  const FlightStackConfig stack = read_flight_stack_config(config, SAGA_TEST_MODELS_DIR);
  sim::EpisodeConfig episode = sim::read_episode_config(config);
  episode.max_speed_mps = speed;
  episode.start.from = from;
  const world::GeometricWorld w(world::generate_map("pillars", config, map_seed));
  const std::unique_ptr<Planner> p = make_flight_planner(planner, stack, speed);
  const sim::EpisodeResult r = sim::run_episode(w, *p, episode, stack.camera, sim::read_quadrotor_params(config),
                                                sim::read_controller_gains(config));
  return {r.outcome, r.plans, r.measured_starts};
}

// Re-anchoring from exact odometry succeeds wherever the reference does, and re-anchors on few
// frames: the SO3 vehicle tracks its reference within the bounds. From the odometry on every frame,
// the expert itself fails on these maps (the loop's fault, not the networks').
TEST(PlanFromFlights, EveryLatticePlannerFliesFromOdometryWhereItFliesFromTheReference) {
  int reference_successes = 0;
  for (const std::string planner : {"expert", "saga", "saga-noppe", "yopo", "saga+check"}) {
    for (const std::uint64_t seed : {1000u, 1003u}) {
      const Flight ref = fly(planner, seed, PlanFrom::kReference, 4.0);
      const Flight re = fly(planner, seed, PlanFrom::kReanchor, 4.0);
      EXPECT_EQ(ref.measured, 0);
      if (ref.outcome == sim::EpisodeOutcome::kSuccess) {
        ++reference_successes;
        EXPECT_EQ(re.outcome, sim::EpisodeOutcome::kSuccess) << planner << " on map " << seed;
      }
      EXPECT_LT(re.measured, re.plans / 10 + 1) << planner << " re-anchored on most frames";
    }
  }
  EXPECT_GE(reference_successes, 8);  // the comparison is about flights that succeed
  const Flight odometry = fly("expert", 1000, PlanFrom::kOdometry, 4.0);
  EXPECT_EQ(odometry.measured, odometry.plans);
}

}  // namespace
}  // namespace saga::plan
