// The map bank: seeded, deterministic, its validation maps apart from its training maps, and a
// run trained from it reproducible and resumable bit for bit.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include <yaml-cpp/yaml.h>

#include "saga/core/error.hpp"
#include "saga/model/model_file.hpp"
#include "saga/train/map_bank.hpp"
#include "saga/train/trainer.hpp"
#include "support/temp_dir.hpp"
#include "support/tiny_bank.hpp"
#include "support/weights.hpp"

namespace saga::train {
namespace {

namespace fs = std::filesystem;

using saga::testing::small_maps;
// The bank folder is made once per process (temp_dir without create clears its path).
BankConfig tiny_bank() {
  static const BankConfig bank = saga::testing::tiny_bank("bank");
  return bank;
}

TEST(MapBank, ValidationMapsAreHeldOutAndTheSameForEveryTrainingSeed) {
  const BankConfig c;  // the defaults: 200 training maps, 20 validation maps
  EXPECT_GE(c.train_maps, 200);
  EXPECT_GE(c.val_maps, 20);
  std::set<std::uint64_t> val;
  for (int k = 0; k < c.val_maps; ++k) val.insert(MapBank(c, {}, {}, 0).val_plan(k).generator_seed);
  EXPECT_EQ(val.size(), static_cast<size_t>(c.val_maps));
  for (std::uint64_t seed : {0ull, 1ull, 7ull, 123456789ull}) {
    const MapBank bank(c, {}, {}, seed);
    std::set<std::uint64_t> train;
    int forests = 0;
    for (int k = 0; k < c.train_maps; ++k) {
      const MapPlan p = bank.train_plan(k);
      train.insert(p.generator_seed);
      EXPECT_FALSE(val.count(p.generator_seed)) << "training map " << k << " of seed " << seed;
      forests += p.generator == "forest";
      if (p.generator == "pillars") {
        EXPECT_GE(p.density, c.pillar_density_min);
        EXPECT_LE(p.density, c.pillar_density_max);
      }
    }
    EXPECT_EQ(train.size(), static_cast<size_t>(c.train_maps)) << "every training map its own seed";
    EXPECT_GT(forests, c.train_maps / 4);
    EXPECT_LT(forests, 3 * c.train_maps / 4);
    for (int k = 0; k < c.val_maps; ++k) EXPECT_TRUE(val.count(bank.val_plan(k).generator_seed));
  }
  // Another training seed, other training maps.
  EXPECT_NE(MapBank(c, {}, {}, 0).train_plan(0).generator_seed, MapBank(c, {}, {}, 1).train_plan(0).generator_seed);
}

TEST(MapBank, EpochsWalkTheWholeBankAndStepsCoverEveryGroup) {
  const BankConfig c;  // 40 maps an epoch of 200: every map once in 5 epochs
  const MapBank bank(c, {}, {}, 3);
  for (int cycle = 0; cycle < 2; ++cycle) {
    std::multiset<int> seen;
    for (int e = 5 * cycle; e < 5 * cycle + 5; ++e) {
      const auto maps = bank.epoch_maps(e);
      ASSERT_EQ(maps.size(), static_cast<size_t>(c.maps_per_epoch));
      seen.insert(maps.begin(), maps.end());
    }
    EXPECT_EQ(seen.size(), 200u);
    for (int k = 0; k < 200; ++k) EXPECT_EQ(seen.count(k), 1u) << "map " << k << " in cycle " << cycle;
  }
  EXPECT_EQ(bank.epoch_maps(2), MapBank(c, {}, {}, 3).epoch_maps(2)) << "deterministic";
  EXPECT_EQ(bank.groups_per_epoch(), 5);
  const std::int64_t steps = 5625;
  int last = 0;
  for (std::int64_t s = 0; s < steps; ++s) {
    const int g = bank.group_of_step(s, steps);
    ASSERT_GE(g, last);
    ASSERT_LE(g, last + 1);
    last = g;
  }
  EXPECT_EQ(last, 4);
  EXPECT_THROW(bank.group_of_step(steps, steps), Error);
  EXPECT_NE(bank.sample_seed(0, 0, 1), bank.sample_seed(0, 0, 0));
  EXPECT_NE(bank.sample_seed(1, 0, 0), bank.sample_seed(0, 0, 0));
  EXPECT_EQ(bank.sample_seed(4, 17, 3), MapBank(c, {}, {}, 3).sample_seed(4, 17, 3));
  BankConfig bad = c;
  bad.maps_per_epoch = 201;
  EXPECT_THROW(MapBank(bad, {}, {}, 0), Error);
}

TEST(MapBank, GroupsAreLoadedAheadAndTheSameWhicheverOrderTheyAreAskedIn) {
  MapBank a(tiny_bank(), small_maps(), {}, 5), b(tiny_bank(), small_maps(), {}, 5);
  a.prepare();
  EXPECT_TRUE(fs::exists(a.train_dir() + "/manifest.yaml"));
  EXPECT_TRUE(fs::exists(a.val_dir() + "/manifest.yaml"));
  const auto g1 = a.group(1, 1);  // b asks for it after others: the same maps, samples and order
  b.group(0, 0);
  b.group(0, 1);
  b.group(1, 0);
  const auto h1 = b.group(1, 1);
  EXPECT_EQ(g1->maps, h1->maps);
  EXPECT_EQ(g1->order, h1->order);
  const std::vector<int> maps = a.epoch_maps(1);
  EXPECT_EQ(g1->maps, (std::vector<int>{maps[2], maps[3]}));
  EXPECT_EQ(g1->esdf->size(), 2);
  ASSERT_EQ(g1->data->size(), 20);
  // The group's maps are the bank's training maps of those indices, and their samples its stored ones.
  const Dataset all = Dataset::open(a.train_dir());
  const Sample first = g1->data->sample(0), same = all.sample(maps[2] * 10);
  EXPECT_EQ(first.depth, same.depth);
  EXPECT_EQ(first.pose.position, same.pose.position);
  EXPECT_EQ(all.map_seeds()[static_cast<size_t>(maps[3])], a.train_plan(maps[3]).generator_seed);
  // Another visit of the same maps, another order.
  EXPECT_NE(a.group(1, 1)->order, MapBank(tiny_bank(), small_maps(), {}, 5).group(2, 0)->order);
  EXPECT_EQ(a.validation()->size(), 12);
  EXPECT_EQ(a.validation()->map_seeds()[1], a.val_plan(1).generator_seed);
  EXPECT_THROW(a.group(0, 2), Error);
  // Steps and groups: every step's group starts at first_step_of_group.
  for (std::int64_t steps : {6, 7, 5625})
    for (int g = 0; g < a.groups_per_epoch(); ++g) {
      const std::int64_t s = a.first_step_of_group(g, steps);
      EXPECT_EQ(a.group_of_step(s, steps), g);
      if (s > 0) EXPECT_EQ(a.group_of_step(s - 1, steps), g - 1);
    }
  // A bank folder made with another configuration is refused, not overwritten.
  BankConfig other = tiny_bank();
  other.samples_per_map = 11;
  EXPECT_THROW(MapBank(other, small_maps(), {}, 5).prepare(), Error);
}

TrainJob bank_job(const std::string& run, int epochs) { return saga::testing::tiny_bank_job(tiny_bank(), run, epochs); }

using saga::testing::weights_of;

TEST(MapBank, TrainingFromTheBankIsReproducibleAndResumesExactlyMidEpoch) {
  const std::string a = saga::testing::temp_dir("bank_a", false), b = saga::testing::temp_dir("bank_b", false),
                    c = saga::testing::temp_dir("bank_c", false);
  const TrainSummary sa = train(bank_job(a, 2));
  EXPECT_EQ(sa.steps, 12);
  train(bank_job(b, 2));
  const auto wa = weights_of(a + "/model.pt"), wb = weights_of(b + "/model.pt");
  for (size_t i = 0; i < wa.size(); ++i) ASSERT_TRUE(torch::equal(wa[i], wb[i])) << "same seed, same weights";
  // Interrupted in the second group of the second epoch (after the checkpoint at step 10), then
  // resumed: the weights of the run in one go.
  struct Interrupt {};
  EXPECT_THROW(train(bank_job(c, 2), [](const TrainProgress& p) {
                 if (p.step == 11) throw Interrupt{};
               }),
               Interrupt);
  TrainJob resume = bank_job(c, 2);
  resume.resume = true;
  train(resume);
  const auto wc = weights_of(c + "/model.pt");
  for (size_t i = 0; i < wa.size(); ++i) ASSERT_TRUE(torch::equal(wa[i], wc[i])) << "parameter " << i;

  // The manifest names the bank's maps; the held-out measures are in it, in log.csv and in saga score.
  const YAML::Node m = YAML::LoadFile(a + "/manifest.yaml");
  EXPECT_EQ(m["dataset"].as<std::string>(), "map bank");
  EXPECT_EQ(m["bank_train_map_seeds"].size(), 6u);
  EXPECT_EQ(m["bank_val_map_seeds"].size(), 2u);
  EXPECT_EQ(m["final_val"]["samples"].as<int>(), 12);
  EXPECT_EQ(m["bank_dirs"].size(), 2u);
  EXPECT_GE(m["final_val"]["safe_choice"].as<double>(), 0.0);
  EXPECT_LE(m["final_val"]["safe_choice"].as<double>(), 1.0);
  EXPECT_EQ(sa.final_val_ranking.checked, 12);
  std::ifstream log(a + "/log.csv");
  std::string header, line;
  std::getline(log, header);
  EXPECT_NE(header.find(",safe_choice,collision_choice,"), std::string::npos) << header;
  int val_rows = 0;
  while (std::getline(log, line))
    if (line.find(",val,") != std::string::npos) {
      ++val_rows;
      EXPECT_EQ(line.find(",,"), std::string::npos) << "a validation row has every measure: " << line;
    }
  EXPECT_EQ(val_rows, 2);
  ScoreJob sj;
  sj.train = bank_job(a, 2).train;
  sj.bank = tiny_bank();
  sj.bank_geometry = small_maps();
  int scored = 0;
  score_models({a + "/model.pt"}, sj, [&](const std::string&, const ScoreReport& r) {
    ++scored;
    EXPECT_EQ(r.samples, 12);
    EXPECT_EQ(r.ranking.top1, sa.final_val_ranking.top1);
    EXPECT_EQ(r.ranking.safe_choice, sa.final_val_ranking.safe_choice);
    EXPECT_EQ(r.ranking.collision_choice, sa.final_val_ranking.collision_choice);
    EXPECT_NEAR(r.loss, sa.final_val_loss, 1e-6 * (1 + sa.final_val_loss));
  });
  EXPECT_EQ(scored, 1);

  // A checkpoint trained on one bank is not resumed on another.
  TrainJob other = bank_job(c, 3);
  other.resume = true;
  other.bank.maps_per_epoch = 3;
  EXPECT_THROW(train(other), Error);
  // A dataset's sample limit has no meaning on the bank: named, not ignored.
  TrainJob limited = bank_job(saga::testing::temp_dir("bank_d", false), 1);
  limited.train.max_samples = 10;
  EXPECT_THROW(train(limited), Error);
}

}  // namespace
}  // namespace saga::train
