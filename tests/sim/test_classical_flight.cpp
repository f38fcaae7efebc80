// Ego-planner and Fast-planner flown by the episode runner as saga eval flies them.
#include <gtest/gtest.h>

#include "saga/plan/classical/ego_planner.hpp"
#include "saga/plan/classical/fast_planner.hpp"
#include "saga/plan/stack/flight_stack.hpp"
#include "saga/sim/episode.hpp"
#include "saga/world/generators.hpp"

namespace saga::sim {
namespace {

TEST(EgoFlight, ReachesTheGoalThroughASeededPillarMapAt2mps) {
  const world::GeometricWorld w(world::generate_pillars({}, 7));
  plan::EgoOptions o;
  o.max_vel_mps = 2.0;
  plan::EgoPlanner ego(o, mapping::OccupancyConfig{}, world::CameraConfig{});
  EpisodeConfig c;
  c.max_speed_mps = 2.0;
  int splines = 0, kept = 0;
  const EpisodeResult r = run_episode(w, ego, c, {}, {}, {},
                                      [&](const PlanEvent& e) {
                                        const plan::PlanResult& p = e.result;
                                        splines += p.best().source == plan::PlanSource::kSpline;
                                        kept += p.best().source == plan::PlanSource::kKeep;
                                      });
  EXPECT_EQ(r.outcome, EpisodeOutcome::kSuccess);
  EXPECT_GT(r.metrics.min_clearance_m, 0.25);
  EXPECT_GT(splines, 20);  // a replan about every 1.5 m of the 70 m
  EXPECT_GT(kept, splines);
  EXPECT_LE(r.metrics.max_speed_mps, 2.0 * std::sqrt(2.0) * 1.1);  // per-axis limits
}

TEST(FastFlight, ReachesTheGoalThroughASeededPillarMapAt2mps) {
  const world::GeometricWorld w(world::generate_pillars({}, 7));
  plan::FastOptions o;
  o.max_vel_mps = 2.0;
  plan::FastPlanner fast(o, mapping::OccupancyConfig{}, world::CameraConfig{});
  EpisodeConfig c;
  c.max_speed_mps = 2.0;
  int splines = 0;
  const EpisodeResult r = run_episode(w, fast, c, {}, {}, {},
                                      [&](const PlanEvent& e) {
                                        const plan::PlanResult& p = e.result;
                                        splines += p.best().source == plan::PlanSource::kSpline;
                                        EXPECT_GE(p.parts.map_ms, 0.0);
                                      });
  EXPECT_EQ(r.outcome, EpisodeOutcome::kSuccess);
  EXPECT_GT(r.metrics.min_clearance_m, 0.25);
  EXPECT_GT(splines, 15);  // a replan about every second of the flight
  EXPECT_EQ(fast.name(), "fast-planner");
}

TEST(EgoFlight, TheDefaultFileEqualsTheBuiltInDefaults) {
  const Config file = Config::load(std::string(SAGA_TEST_CONFIG_DIR) + "/default.yaml");
  const plan::FlightStackConfig a = plan::read_flight_stack_config(file), b = plan::read_flight_stack_config(Config());
  EXPECT_EQ(a.ego.control_spacing_m, b.ego.control_spacing_m);
  EXPECT_EQ(a.ego.max_acc_mps2, b.ego.max_acc_mps2);
  EXPECT_EQ(a.ego.check_fraction, b.ego.check_fraction);
  EXPECT_EQ(a.ego.lbfgs_memory, b.ego.lbfgs_memory);
  EXPECT_EQ(a.ego.search.max_expansions, b.ego.search.max_expansions);
  EXPECT_EQ(a.fast.lambda_smooth, b.fast.lambda_smooth);
  EXPECT_EQ(a.fast.lambda_feas, b.fast.lambda_feas);
  EXPECT_EQ(a.fast.max_evaluations, b.fast.max_evaluations);
  EXPECT_EQ(a.fast.replan_interval_s, b.fast.replan_interval_s);
  EXPECT_EQ(a.fast.check_fraction, b.fast.check_fraction);
  EXPECT_EQ(a.map.inflation_m, b.map.inflation_m);
  EXPECT_EQ(a.map.size_m, b.map.size_m);
  EXPECT_EQ(a.map.pixel_stride, b.map.pixel_stride);
  EXPECT_EQ(a.map.p_occupied, b.map.p_occupied);
}

}  // namespace
}  // namespace saga::sim
