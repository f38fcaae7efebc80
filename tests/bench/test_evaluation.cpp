#include <cmath>
#include <filesystem>
#include <limits>

#include <gtest/gtest.h>

#include "saga/bench/evaluation.hpp"
#include "saga/bench/figures.hpp"
#include "saga/bench/tables.hpp"
#include "../sim/test_planners.hpp"
#include "saga/core/file_io.hpp"
#include "support/error_message.hpp"
#include "support/temp_dir.hpp"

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
  const auto p = s.find("\"wall_s\":");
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

// Resumable runs: a journal keeps every flown episode; a run that finds one flies only the rest,
// and ends with the records of an uninterrupted run.
TEST(Evaluation, AJournalResumesWithoutFlyingFinishedEpisodesAgain) {
  const std::string dir = saga::testing::temp_dir("journal");
  const auto whole = run_evaluation(config(), small_maps(), factory());
  int flown = 0;
  const PlannerFactory counting = [&flown](const std::string& name, double speed) {
    struct Counting final : plan::Planner {
      Counting(std::unique_ptr<plan::Planner> p, int* n) : inner(std::move(p)), count(n) {}
      plan::PlanResult plan(const plan::PlanRequest& r) override { return inner->plan(r); }
      void reset() override {
        ++*count;  // once per episode
        inner->reset();
      }
      std::string name() const override { return inner->name(); }
      std::unique_ptr<plan::Planner> inner;
      int* count;
    };
    return std::make_unique<Counting>(factory()(name, speed), &flown);
  };
  EvalConfig c = config();
  c.threads = 1;
  c.journal_path = dir + "/episodes.partial.jsonl";
  c.journal_identity = "test run";
  // A first run that stopped after 5 of 16 episodes, its last line torn by the kill.
  {
    std::string partial = "{\"saga_eval_journal\":1,\"identity\":\"test run\"}\n";
    for (int k = 0; k < 5; ++k) partial += to_json_line(whole[static_cast<size_t>(k)]) + "\n";
    partial += to_json_line(whole[5]).substr(0, 40);
    write_file_atomically(c.journal_path, partial);
  }
  const auto resumed = run_evaluation(c, small_maps(), counting);
  EXPECT_EQ(flown, 11);
  ASSERT_EQ(resumed.size(), whole.size());
  for (size_t i = 0; i < whole.size(); ++i)
    EXPECT_EQ(without_wall_time(to_json_line(resumed[i])), without_wall_time(to_json_line(whole[i])));
  // The journal now holds all 16, so a third run flies nothing.
  flown = 0;
  EXPECT_EQ(results_csv(run_evaluation(c, small_maps(), counting)), results_csv(whole));
  EXPECT_EQ(flown, 0);
  // Another command's journal is refused rather than mixed in.
  EvalConfig other = c;
  other.journal_identity = "another run";
  EXPECT_NE(saga::testing::error_message([&] { run_evaluation(other, small_maps(), factory()); })
                .find("journal of another evaluation"),
            std::string::npos);
}

// An empty shard (more shards than episodes) is valid: no records, and a table that says so.
TEST(Evaluation, AnEmptyShardIsValid) {
  EvalConfig c = config();
  c.shard_count = 8;
  c.shard_index = 7;
  const auto none = run_evaluation(c, small_maps(), factory());
  EXPECT_TRUE(none.empty());
  EXPECT_NE(results_table_markdown(none).find("No episodes"), std::string::npos);
  EXPECT_EQ(results_csv(none).find('\n'), results_csv(none).size() - 1);  // the header alone
}

// A planner that fails (NaN out of a network) is its own outcome, not a timeout, and the table
// says where it happened.
TEST(Evaluation, APlannerErrorIsItsOwnOutcome) {
  EvalConfig c = config();
  c.planners = {"failing"};
  c.speeds = {2};
  c.episodes = 2;
  const auto records = run_evaluation(c, small_maps(), [](const std::string&, double) {
    return std::make_unique<sim::testing::FailingPlanner>(3);
  });
  ASSERT_EQ(records.size(), 2u);
  for (const auto& r : records) {
    EXPECT_EQ(r.outcome, sim::EpisodeOutcome::kPlannerError);
    EXPECT_EQ(from_json_line(to_json_line(r)).outcome, sim::EpisodeOutcome::kPlannerError);
  }
  EXPECT_NE(results_table_markdown(records).find("failing at 2 m/s failed in 2 episode(s)"), std::string::npos);
  // No success, so no mean metric: empty CSV fields, not "nan" (the soak found them).
  const std::string csv = results_csv(records);
  EXPECT_EQ(csv.find("nan"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",failing,2,0,0,,,,,,"), std::string::npos) << csv;
  // Speeds that would never end are refused by name before any flight.
  EvalConfig slow = config();
  slow.speeds = {0.01};
  EXPECT_NE(saga::testing::error_message([&] { run_evaluation(slow, small_maps(), factory()); })
                .find("episode.max_speed_mps (the tested speed): 0.01 is out of range [0.5, 20]"),
            std::string::npos);
}

TEST(Evaluation, RecordsRoundTripAndTheTableMarksTheBest) {
  const auto records = run_evaluation(config(), small_maps(), factory());
  for (const auto& r : records) {
    const EpisodeRecord back = from_json_line(to_json_line(r));
    EXPECT_EQ(to_json_line(back), to_json_line(r));
  }
  EXPECT_THROW(from_json_line("{\"planner\": \"x\"}"), Error);
  EXPECT_THROW(from_json_line("not json"), Error);
  EXPECT_THROW(from_json_line("[1, 2]"), Error);
  std::string wrong = to_json_line(records.front());
  wrong.replace(wrong.find("\"plans\":"), 8, "\"plans\":\"x\",\"_\":");
  EXPECT_THROW(from_json_line(wrong), Error);
  // More plans started from the odometry than plans: refused.
  std::string too_many = to_json_line(records.front());
  too_many.replace(too_many.find("\"measured_starts\":0"), 19, "\"measured_starts\":999999");
  EXPECT_THROW(from_json_line(too_many), Error);
  std::string dropped = to_json_line(records.front());
  dropped.replace(dropped.find("\"dropped_frames\":0"), 18, "\"dropped_frames\":17");
  EXPECT_EQ(from_json_line(dropped).dropped_frames, 17);
  dropped.replace(dropped.find("\"dropped_frames\":17"), 19, "\"dropped_frames\":-1");
  EXPECT_THROW(from_json_line(dropped), Error);
  // A record of the first format (", "-separated, 10 digits, a bare inf on a map with no
  // obstacles, no anchor_switch_rate): still read, the rate and the inf as NaN.
  const std::string old =
      "{\"planner\": \"saga\", \"speed\": 2, \"episode\": 3, \"map_seed\": 1003, \"outcome\": \"success\", "
      "\"time_s\": 41.5, \"length_m\": 70.01234567, \"avg_safety_m\": inf, \"min_safety_m\": inf, "
      "\"smoothness\": 1.25, \"latency_ms\": 0.9, \"max_speed_mps\": 2.1, \"plans\": 1245, \"sim_time_s\": 41.5, "
      "\"wall_s\": 3.2, \"path\": [[-35, 0, 1.5], [-34.5, 0.1, 1.5]]}";
  const EpisodeRecord o = from_json_line(old);
  EXPECT_EQ(o.planner, "saga");
  EXPECT_EQ(o.map_seed, 1003u);
  EXPECT_EQ(o.plans, 1245);
  EXPECT_EQ(o.measured_starts, 0);  // written before plan_from: every plan from the reference
  EXPECT_EQ(o.dropped_frames, 0);   // and before the latency part: every frame planned on
  EXPECT_DOUBLE_EQ(o.metrics.length_m, 70.01234567);
  EXPECT_TRUE(std::isnan(o.metrics.anchor_switch_rate));
  EXPECT_TRUE(std::isnan(o.metrics.avg_clearance_m));
  ASSERT_EQ(o.path.size(), 2u);
  EXPECT_EQ(o.path[1], Vec3(-34.5, 0.1, 1.5));
  // What is written is JSON: no bare non-finite numbers.
  EpisodeRecord r = records.front();
  r.metrics.min_clearance_m = std::numeric_limits<double>::infinity();
  EXPECT_EQ(to_json_line(r).find("inf"), std::string::npos);
  EXPECT_NE(to_json_line(r).find("\"min_safety_m\":null"), std::string::npos);
  const std::string table = results_table_markdown(records);
  EXPECT_NE(table.find("| Velocity | Metric | goal | straight |"), std::string::npos) << table;
  EXPECT_NE(table.find("Success Rate"), std::string::npos);
  EXPECT_NE(table.find("**"), std::string::npos);
  EXPECT_NE(table.find("2 m/s"), std::string::npos);
  EXPECT_NE(table.find("4 m/s"), std::string::npos);
  EXPECT_NE(table.find("other than the ground"), std::string::npos) << table;  // the caption
  const std::string csv = results_csv(records);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);  // header + 2 planners x 2 speeds
  // The guide's stalls round-trip, count into the CSV and the failures row; a record written
  // before them has none, and more stalls than plans are refused.
  std::vector<EpisodeRecord> three(3, records.front());
  three[0].outcome = sim::EpisodeOutcome::kCollision;
  three[1].outcome = sim::EpisodeOutcome::kTimeout;
  three[1].stalls = 2;
  three[2].outcome = sim::EpisodeOutcome::kTimeout;
  EXPECT_EQ(from_json_line(to_json_line(three[1])).stalls, 2);
  EXPECT_EQ(o.stalls, 0);
  std::string stalls = to_json_line(three[1]);
  stalls.replace(stalls.find("\"stalls\":2"), 10, "\"stalls\":99999999");
  EXPECT_THROW(from_json_line(stalls), Error);
  EXPECT_NE(results_csv(three).find(",1,2,2\n"), std::string::npos) << results_csv(three);
  EXPECT_NE(results_table_markdown(three).find("| | Collisions / Timeouts | 1 / 2 (2 stalls) |"), std::string::npos)
      << results_table_markdown(three);
}

// The Wilson score interval against values computed by hand from its formula (and against the
// normal approximation's centre where n is large), and its ends exact.
TEST(Figures, WilsonIntervalsAreTheClosedForm) {
  const auto near = [](std::pair<double, double> got, double lo, double hi) {
    EXPECT_NEAR(got.first, lo, 5e-5);
    EXPECT_NEAR(got.second, hi, 5e-5);
  };
  near(wilson_interval(5, 10), 0.236593, 0.763407);
  near(wilson_interval(50, 50), 0.928652, 1.0);
  near(wilson_interval(0, 10), 0.0, 0.277533);
  near(wilson_interval(49, 50), 0.895046, 0.996461);
  near(wilson_interval(0, 0), 0.0, 1.0);
  for (int n = 1; n <= 200; n += 7)
    for (int k = 0; k <= n; k += std::max(1, n / 5)) {
      const auto [lo, hi] = wilson_interval(k, n);
      const double p = static_cast<double>(k) / n;
      EXPECT_LE(lo, p + 1e-12);
      EXPECT_GE(hi, p - 1e-12);
      EXPECT_GE(lo, 0.0);
      EXPECT_LE(hi, 1.0);
      // Symmetric: k of n and n - k of n mirror each other.
      const auto [mlo, mhi] = wilson_interval(n - k, n);
      EXPECT_NEAR(lo, 1.0 - mhi, 1e-12);
      EXPECT_NEAR(hi, 1.0 - mlo, 1e-12);
    }
}

// The figures of an evaluation: PNGs that decode, of a plot's size, for records and for none.
TEST(Figures, EveryFigureIsWrittenForRecordsAndForNone) {
  const auto dir = saga::testing::temp_dir("figures");
  const auto records = run_evaluation(config(), small_maps(), factory());
  ASSERT_FALSE(records.empty());
  write_success_rate_png(records, dir + "/success_rate.png");
  write_metric_pngs(records, dir);
  for (const char* f : {"success_rate.png", "min_safety.png", "time.png", "latency.png"}) {
    const std::string png = read_file(dir + "/" + f, "figure");
    ASSERT_GT(png.size(), 1000u) << f;
    EXPECT_EQ(png.substr(1, 3), "PNG") << f;
  }
  const std::string empty = dir + "/empty";
  std::filesystem::create_directories(empty);
  write_success_rate_png({}, empty + "/success_rate.png");
  write_metric_pngs({}, empty);
  EXPECT_TRUE(std::filesystem::exists(empty + "/latency.png"));
}

}  // namespace
}  // namespace saga::bench
