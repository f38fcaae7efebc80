#include <cmath>

#include <gtest/gtest.h>

#include "saga/bench/evaluation.hpp"
#include "../sim/test_planners.hpp"

namespace saga::bench {
namespace {

Config small_maps() {
  Config c;
  for (const char* s : {"pillars.x_min=-15", "pillars.x_max=15", "pillars.y_min=-8", "pillars.y_max=8",
                        "pillars.start_x=-12", "pillars.goal_x=12", "pillars.start_goal_y_range=4",
                        "pillars.density_per_m2=0.05", "episode.ideal_tracking=true"})
    c.set(s);
  return c;
}

PlannerFactory factory() {
  return [](const std::string& name, double speed) -> std::unique_ptr<plan::Planner> {
    if (name == "straight") return std::make_unique<sim::testing::GoalPlanner>(speed, Vec3::UnitX());
    return std::make_unique<sim::testing::GoalPlanner>(speed);
  };
}

EvalConfig config() {
  EvalConfig c;
  c.planners = {"goal", "straight"};
  c.speeds = {2, 4};
  c.episodes = 4;
  c.seed = 1000;
  return c;
}

std::string without_wall_time(std::string s) {
  const auto p = s.find("\"wall_s\": ");
  const auto e = s.find(',', p);
  return s.erase(p, e - p);
}

TEST(Evaluation, DeterministicSameMapsForEveryPlannerAndShardable) {
  const auto a = run_evaluation(config(), small_maps(), factory());
  EvalConfig c2 = config();
  c2.threads = 1;
  const auto b = run_evaluation(c2, small_maps(), factory());
  ASSERT_EQ(a.size(), 16u);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(without_wall_time(to_json_line(a[i])), without_wall_time(to_json_line(b[i])));
  for (const auto& r : a) EXPECT_EQ(r.map_seed, 1000u + static_cast<std::uint64_t>(r.episode));
  // Two shards hold the same episodes as the whole run.
  EvalConfig s0 = config(), s1 = config();
  s0.shard_count = s1.shard_count = 2;
  s1.shard_index = 1;
  auto parts = run_evaluation(s0, small_maps(), factory());
  const auto p1 = run_evaluation(s1, small_maps(), factory());
  parts.insert(parts.end(), p1.begin(), p1.end());
  EXPECT_EQ(results_csv(parts), results_csv(a));
  EvalConfig bad = config();
  bad.shard_index = 2;
  bad.shard_count = 2;
  EXPECT_THROW(run_evaluation(bad, small_maps(), factory()), Error);
}

TEST(Evaluation, RecordsRoundTripAndTheTableMarksTheBest) {
  const auto records = run_evaluation(config(), small_maps(), factory());
  for (const auto& r : records) {
    const EpisodeRecord back = from_json_line(to_json_line(r));
    EXPECT_EQ(to_json_line(back), to_json_line(r));
  }
  EXPECT_THROW(from_json_line("{\"planner\": \"x\"}"), Error);
  // A record written before anchor_switch_rate existed still reads, the rate as NaN.
  std::string old = to_json_line(records.front());
  const auto at = old.find(", \"anchor_switch_rate\": ");
  ASSERT_NE(at, std::string::npos);
  old.erase(at, old.find(", \"plans\": ") - at);
  EXPECT_TRUE(std::isnan(from_json_line(old).metrics.anchor_switch_rate));
  EXPECT_EQ(from_json_line(old).plans, records.front().plans);
  const std::string table = results_table_markdown(records);
  EXPECT_NE(table.find("| Velocity | Metric | goal | straight |"), std::string::npos) << table;
  EXPECT_NE(table.find("Success Rate"), std::string::npos);
  EXPECT_NE(table.find("**"), std::string::npos);
  EXPECT_NE(table.find("2 m/s"), std::string::npos);
  EXPECT_NE(table.find("4 m/s"), std::string::npos);
  EXPECT_NE(table.find("other than the ground"), std::string::npos) << table;  // the caption
  const std::string csv = results_csv(records);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);  // header + 2 planners x 2 speeds
}

}  // namespace
}  // namespace saga::bench
