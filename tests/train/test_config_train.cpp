#include <gtest/gtest.h>

#include <cmath>

#include "saga/core/config.hpp"
#include "saga/model/model_config.hpp"
#include "saga/train/augment.hpp"
#include "saga/train/cost.hpp"
#include "saga/train/dataset.hpp"
#include "saga/train/closed_loop.hpp"
#include "saga/train/trainer.hpp"

namespace saga::train {
namespace {

TEST(TrainConfigFile, DefaultFileEqualsBuiltInDefaults) {
  const Config file = Config::load(std::string(SAGA_TEST_CONFIG_DIR) + "/default.yaml");
  const Config none;
  EXPECT_EQ(model::read_model_config(file).to_yaml(), model::read_model_config(none).to_yaml());
  const CostWeights a = read_cost_weights(file), b = read_cost_weights(none);
  EXPECT_DOUBLE_EQ(a.smoothness, b.smoothness);
  EXPECT_DOUBLE_EQ(a.acceleration, b.acceleration);
  EXPECT_EQ(a.safety, b.safety);
  EXPECT_EQ(a.goal, b.goal);
  EXPECT_EQ(a.goal_lateral, b.goal_lateral);
  EXPECT_EQ(a.safety_samples, b.safety_samples);
  EXPECT_EQ(a.safety_d0_m, b.safety_d0_m);
  EXPECT_EQ(a.safety_sigma_m, b.safety_sigma_m);
  EXPECT_EQ(a.ceiling_m, b.ceiling_m);
  EXPECT_EQ(a.barrier, b.barrier);
  EXPECT_EQ(a.barrier_m, b.barrier_m);
  EXPECT_EQ(a.score_ranking, b.score_ranking);
  EXPECT_EQ(a.ranking_temperature, b.ranking_temperature);
  EXPECT_EQ(a.score_objective, b.score_objective);
  EXPECT_EQ(a.score_collision_m, b.score_collision_m);
  const ClosedLoopConfig la = read_closed_loop_config(file), lb = read_closed_loop_config(none);
  EXPECT_EQ(la.share, lb.share);
  EXPECT_FALSE(la.enabled()) << "the paper's training: no flown states";
  EXPECT_EQ(la.first_epoch, lb.first_epoch);
  EXPECT_EQ(la.every_epochs, lb.every_epochs);
  EXPECT_EQ(la.maps, lb.maps);
  EXPECT_EQ(la.speeds, lb.speeds);
  EXPECT_EQ(la.keep_every, lb.keep_every);
  EXPECT_EQ(la.rounds_kept, lb.rounds_kept);
  EXPECT_EQ(la.threads, lb.threads);
  EXPECT_EQ(read_train_config(file).keep_epoch_models, read_train_config(none).keep_epoch_models);
  for (const char* bad : {"closed_loop: {share: 1.5}", "closed_loop: {share: .nan}", "closed_loop: {every_epochs: 0}",
                          "closed_loop: {speeds: []}", "closed_loop: {speeds: [0.1]}", "closed_loop: {keep_every: 0}",
                          "closed_loop: {maps: 0}", "closed_loop: {rounds: 3}"})
    EXPECT_THROW(read_closed_loop_config(Config::from_string(bad, "t")), Error) << bad;
  const AugmentConfig ga = read_augment_config(file), gb = read_augment_config(none);
  EXPECT_EQ(ga.vy_sigma, gb.vy_sigma);
  EXPECT_EQ(ga.goal_pull_probability, gb.goal_pull_probability);
  EXPECT_EQ(ga.goal_pull_min_m, gb.goal_pull_min_m);
  EXPECT_EQ(ga.stereo_share, gb.stereo_share);
  EXPECT_THROW(read_augment_config(Config::from_string("augment: {stereo_share: 1.5}", "t")), Error);
  const DatasetConfig da = read_dataset_config(file), db = read_dataset_config(none);
  EXPECT_EQ(da.maps, db.maps);
  EXPECT_EQ(da.samples_per_map, db.samples_per_map);
  EXPECT_EQ(da.pillar_density_max, db.pillar_density_max);
  EXPECT_EQ(da.esdf_resolution_m, db.esdf_resolution_m);
  EXPECT_EQ(da.esdf_above_m, db.esdf_above_m);
  EXPECT_EQ(da.pose_margin_m, db.pose_margin_m);
  const TrainConfig ta = read_train_config(file), tb = read_train_config(none);
  EXPECT_EQ(ta.epochs, tb.epochs);
  EXPECT_EQ(ta.batch_size, tb.batch_size);
  EXPECT_EQ(ta.learning_rate, tb.learning_rate);
  EXPECT_EQ(ta.lr_schedule, tb.lr_schedule);
  EXPECT_EQ(ta.checkpoint_every_steps, tb.checkpoint_every_steps);
  EXPECT_EQ(ta.init_from, tb.init_from);
  EXPECT_EQ(ta.precision, tb.precision);
  EXPECT_EQ(ta.depth_store, tb.depth_store);
  EXPECT_EQ(ta.fused_norm, tb.fused_norm);
  EXPECT_EQ(ta.blocked_layout, tb.blocked_layout);
  try {
    read_train_config(Config::from_string("train: {blocked_layout: true, precision: bf16}", "t"));
    ADD_FAILURE() << "blocked_layout with bf16 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("train.blocked_layout runs in float32 only"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(read_train_config(Config::from_string("train: {blocked_layout: true}", "t")).blocked_layout);
  EXPECT_THROW(model::read_model_config(Config::from_string("model: {arch: transformer}", "t")), Error);
  EXPECT_THROW(read_train_config(Config::from_string("train: {val_fraction: 1.5}", "t")), Error);
}

TEST(StereoAugmentation, AShareOfTheSamplesSeesTheStereoModelSeededAndNoneAtZero) {
  // A wall 3 m ahead, a near post 0.8 m ahead at the left third: at share 1 every image changes
  // (noise, the post's shadow, 1 mm units), the same seed alike; at share 0 none; at 0.5 about half.
  const int W = 160, H = 96;
  std::vector<float> scene(static_cast<size_t>(W) * H, 3.0f);
  for (int v = 0; v < H; ++v)
    for (int u = 50; u < 60; ++u) scene[static_cast<size_t>(v) * W + u] = 0.8f;
  AugmentConfig c = read_augment_config(Config::from_string("augment: {stereo_share: 1.0}", "t"));
  std::vector<float> a = scene, b = scene, other = scene;
  sense_depth(a, W, H, c, 11);
  sense_depth(b, W, H, c, 11);
  sense_depth(other, W, H, c, 12);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, scene);
  EXPECT_NE(a, other);
  // The shadow: background pixels just left of the post (the second imager to the right sees
  // behind it) are holes, fB (1/0.8 - 1/3) = 80 x 0.05 x 0.92 = 3.7 px wide.
  int holes = 0;
  for (int v = 0; v < H; ++v) holes += !world::DepthImage::is_hit(a[static_cast<size_t>(v) * W + 47]);
  EXPECT_GT(holes, H / 2);
  AugmentConfig off;
  std::vector<float> clean = scene;
  sense_depth(clean, W, H, off, 11);
  EXPECT_EQ(clean, scene);
  c.stereo_share = 0.5;
  int changed = 0;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    std::vector<float> d = scene;
    sense_depth(d, W, H, c, seed);
    changed += d != scene;
  }
  EXPECT_NEAR(changed, 100, 25);  // binomial(200, 0.5): sigma 7
  std::vector<float> wrong(10, 1.0f);
  c.stereo_share = 1.0;
  EXPECT_THROW(sense_depth(wrong, W, H, c, 1), Error);
}

TEST(TrainConfigFile, LearningRateSchedules) {
  TrainConfig c;
  c.learning_rate = 2e-4;
  for (std::int64_t s : {0, 7, 99}) EXPECT_EQ(learning_rate_at(c, s, 100), 2e-4);  // constant
  c.lr_schedule = "cosine";
  EXPECT_DOUBLE_EQ(learning_rate_at(c, 0, 101), 2e-4);
  EXPECT_NEAR(learning_rate_at(c, 25, 101), 1e-4 * (1.0 + std::sqrt(0.5)), 1e-18);  // a quarter of the way
  EXPECT_NEAR(learning_rate_at(c, 50, 101), 1e-4, 1e-18);
  EXPECT_NEAR(learning_rate_at(c, 100, 101), 0.0, 1e-18);
  for (std::int64_t s = 1; s < 101; ++s) EXPECT_LT(learning_rate_at(c, s, 101), learning_rate_at(c, s - 1, 101));
  EXPECT_THROW(learning_rate_at(c, 101, 101), Error);
  EXPECT_EQ(read_train_config(Config::from_string("train: {lr_schedule: cosine}", "t")).lr_schedule, "cosine");
  try {
    read_train_config(Config::from_string("train: {lr_schedule: linear}", "t"));
    FAIL() << "an unknown schedule was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("constant or cosine"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace saga::train
