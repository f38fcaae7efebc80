#include <gtest/gtest.h>

#include "support/temp_dir.hpp"
#include "support/weights.hpp"

#include <filesystem>
#include <fstream>
#include <limits>

#include <yaml-cpp/yaml.h>

#include "saga/core/error.hpp"
#include "saga/model/model_file.hpp"
#include "saga/train/dataset.hpp"
#include "saga/train/trainer.hpp"
#include "support/error_message.hpp"

namespace saga::train {
namespace {

namespace fs = std::filesystem;

// The run of a TrainJob, its fields as arguments.
TrainSummary train(const model::ModelConfig& m, const TrainConfig& t, const CostWeights& w, const AugmentConfig& a,
                   const std::string& data, const std::string& run, bool resume, const std::string& command,
                   const std::function<void(const TrainProgress&)>& progress = {}) {
  return saga::train::train(TrainJob{m, t, w, a, data, run, resume, command}, progress);
}

std::string temp_dir(const char* name) { return saga::testing::temp_dir(name, /*create=*/false); }

const std::string& dataset() {
  static const std::string dir = [] {
    const std::string d = temp_dir("data");
    DatasetConfig c;
    c.maps = 2;
    c.samples_per_map = 40;
    c.map_size_x_m = 20;
    c.map_size_y_m = 20;
    c.pose_margin_m = 3;
    generate_dataset(c, {}, d);
    return d;
  }();
  return dir;
}

TrainConfig tiny() {
  TrainConfig t;
  t.epochs = 2;
  t.batch_size = 8;
  t.threads = 1;  // bit-for-bit reproducible
  t.checkpoint_every_steps = 3;
  t.log_every_steps = 2;
  t.seed = 3;
  return t;
}

using saga::testing::weights_of;

TEST(Trainer, WritesLogModelAndManifestAndLearns) {
  const std::string run = temp_dir("a");
  TrainConfig t = tiny();
  t.epochs = 3;
  const TrainSummary s = train({}, t, {}, {}, dataset(), run, false, "test");
  EXPECT_EQ(s.steps, 3 * (72 / 8));  // 80 samples, 8 for validation
  EXPECT_TRUE(fs::exists(run + "/model.pt"));
  EXPECT_TRUE(fs::exists(run + "/manifest.yaml"));
  std::ifstream log(run + "/log.csv");
  std::string header, line;
  std::getline(log, header);
  EXPECT_EQ(header.rfind("epoch,step,split,samples,loss", 0), 0u);
  int train_rows = 0, val_rows = 0;
  double first_loss = -1, last_loss = 0;
  while (std::getline(log, line)) {
    if (line.find(",train,") != std::string::npos) {
      ++train_rows;
      std::stringstream ls(line);
      std::string cell;
      for (int c = 0; c < 5; ++c) std::getline(ls, cell, ',');
      if (first_loss < 0) first_loss = std::stod(cell);
      last_loss = std::stod(cell);
    }
    val_rows += line.find(",val,") != std::string::npos;
  }
  EXPECT_EQ(val_rows, 3);
  EXPECT_GT(train_rows, 5);
  EXPECT_NE(header.find(",top1,top3,regret,"), std::string::npos) << header;
  // The offline measure: saga score on the model equals the last validation row's, and is a rate.
  const ScoreReport r = score_model(run + "/model.pt", dataset(), t, {}, {});
  EXPECT_EQ(r.samples, 8);
  EXPECT_EQ(r.ranking.top1_rate(), s.final_val_ranking.top1_rate());
  EXPECT_EQ(r.ranking.top3_rate(), s.final_val_ranking.top3_rate());
  EXPECT_NEAR(r.ranking.mean_regret(), s.final_val_ranking.mean_regret(), 1e-9);
  EXPECT_NEAR(r.loss, s.final_val_loss, 1e-6 * (1 + s.final_val_loss));
  EXPECT_LE(r.ranking.top1, r.ranking.top3);
  EXPECT_GE(r.ranking.mean_regret(), 0.0);
  EXPECT_EQ(score_model(run + "/model.pt", dataset(), t, {}, {}, /*all_samples=*/true).samples, 80);
  EXPECT_LT(last_loss, first_loss) << "the loss goes down";
  const auto m = model::load_model(run + "/model.pt");
  EXPECT_NE(m.metadata_yaml.find("final_val"), std::string::npos);
  // A second run into the same folder without --resume is refused.
  EXPECT_THROW(train({}, t, {}, {}, dataset(), run, false, "test"), Error);
}

TEST(Trainer, SameSeedSameModelAndResumeContinuesExactly) {
  const std::string a = temp_dir("b"), b = temp_dir("c"), c = temp_dir("d");
  train({}, tiny(), {}, {}, dataset(), a, false, "test");
  train({}, tiny(), {}, {}, dataset(), b, false, "test");
  const auto wa = weights_of(a + "/model.pt"), wb = weights_of(b + "/model.pt");
  for (size_t i = 0; i < wa.size(); ++i) ASSERT_TRUE(torch::equal(wa[i], wb[i]));
  // Interrupted after the first epoch, then resumed: the same weights as the run in one go.
  TrainConfig first = tiny();
  first.epochs = 1;
  train({}, first, {}, {}, dataset(), c, false, "test");
  train({}, tiny(), {}, {}, dataset(), c, true, "test");
  const auto wc = weights_of(c + "/model.pt");
  for (size_t i = 0; i < wa.size(); ++i) ASSERT_TRUE(torch::equal(wa[i], wc[i])) << "parameter " << i;
}

TEST(Trainer, ABudgetStopsAtACheckpointAndResumingEndsOnTheWeightsOfOneRun) {
  const std::string whole = temp_dir("budget-whole"), steps = temp_dir("budget-steps"), minutes = temp_dir("budget-min");
  train({}, tiny(), {}, {}, dataset(), whole, false, "test");
  const auto w = weights_of(whole + "/model.pt");
  // Three steps an invocation (9 steps an epoch, 18 in all): stopped inside the first epoch, at
  // its end (after the epoch's validation and checkpoint) and inside the second, each time at a
  // checkpoint and without a model file.
  std::vector<std::int64_t> stops;
  for (int run = 0; run < 10; ++run) {
    TrainJob job{{}, tiny(), {}, {}, dataset(), steps, run > 0, "test"};
    job.max_steps = 3;
    const TrainSummary s = saga::train::train(job);
    EXPECT_EQ(s.steps_total, 18);
    if (!s.stopped) break;
    stops.push_back(s.steps);
    EXPECT_TRUE(fs::exists(steps + "/checkpoint.pt"));
    EXPECT_FALSE(fs::exists(steps + "/model.pt"));
  }
  EXPECT_EQ(stops, (std::vector<std::int64_t>{3, 6, 9, 12, 15}));
  const auto ws = weights_of(steps + "/model.pt");
  ASSERT_EQ(ws.size(), w.size());
  for (size_t i = 0; i < w.size(); ++i) ASSERT_TRUE(torch::equal(w[i], ws[i])) << "parameter " << i;
  // A time budget too short for one step is refused by name (stopping there would stop there
  // again every time); the folder then starts the run as if new.
  TrainJob brief{{}, tiny(), {}, {}, dataset(), minutes, false, "test"};
  brief.max_minutes = 1e-6;
  const std::string why = saga::testing::error_message([&] { saga::train::train(brief); });
  EXPECT_NE(why.find("--max-minutes"), std::string::npos) << why;
  EXPECT_NE(why.find("does not fit one step"), std::string::npos) << why;
  EXPECT_FALSE(fs::exists(minutes + "/checkpoint.pt"));
  train({}, tiny(), {}, {}, dataset(), minutes, true, "test");
  const auto wm = weights_of(minutes + "/model.pt");
  for (size_t i = 0; i < w.size(); ++i) ASSERT_TRUE(torch::equal(w[i], wm[i])) << "parameter " << i;
  // Parked: each checkpoint also in one file with the log inside, small enough to commit; the run
  // folder lost (a fresh clone), --resume starts from the file alone and ends on the same weights;
  // the file is gone once the run has ended.
  const std::string parked = temp_dir("budget-parked"), park = temp_dir("budget-park") + "/runs/saga.ckpt";
  TrainJob p1{{}, tiny(), {}, {}, dataset(), parked, false, "test"};
  p1.max_steps = 11;
  p1.park_path = park;
  ASSERT_TRUE(saga::train::train(p1).stopped);
  ASSERT_TRUE(fs::exists(park));
  EXPECT_LE(static_cast<std::int64_t>(fs::file_size(park)), kMaxParkBytes);
  TrainJob again = p1;  // over the park file without --resume: refused by name
  again.run_dir = temp_dir("budget-other");
  EXPECT_NE(saga::testing::error_message([&] { saga::train::train(again); }).find("--resume"), std::string::npos);
  {  // a damaged park file is named, and left as it was
    const std::string damaged = temp_dir("budget-damaged") + ".ckpt";
    fs::create_directories(fs::path(damaged).parent_path());
    std::ofstream(damaged) << "not a checkpoint";
    TrainJob d{{}, tiny(), {}, {}, dataset(), temp_dir("budget-from-damaged"), true, "test"};
    d.park_path = damaged;
    EXPECT_NE(saga::testing::error_message([&] { saga::train::train(d); }).find(damaged), std::string::npos);
    EXPECT_TRUE(fs::exists(damaged));
  }
  {  // --resume --park with neither a checkpoint nor a park file: refused, not a fresh start
    TrainJob none{{}, tiny(), {}, {}, dataset(), temp_dir("budget-none"), true, "test"};
    none.park_path = temp_dir("budget-none-park") + ".ckpt";
    EXPECT_NE(saga::testing::error_message([&] { saga::train::train(none); }).find("nothing to continue"), std::string::npos);
  }
  fs::remove_all(parked);
  TrainJob p2{{}, tiny(), {}, {}, dataset(), parked, true, "test"};
  p2.park_path = park;
  EXPECT_FALSE(saga::train::train(p2).stopped);
  EXPECT_FALSE(fs::exists(park));
  const auto wp = weights_of(parked + "/model.pt");
  for (size_t i = 0; i < w.size(); ++i) ASSERT_TRUE(torch::equal(w[i], wp[i])) << "parameter " << i;
  std::ifstream log(parked + "/log.csv");
  std::string first_row;
  std::getline(log, first_row);
  std::getline(log, first_row);
  EXPECT_EQ(first_row.rfind("0,2,train", 0), 0u) << first_row;  // the rows before the park, from the file
  // Bad budgets are named.
  TrainJob bad{{}, tiny(), {}, {}, dataset(), temp_dir("budget-bad"), false, "test"};
  bad.max_minutes = -1;
  EXPECT_NE(saga::testing::error_message([&] { saga::train::train(bad); }).find("--max-minutes"), std::string::npos);
  bad.max_minutes = 0;
  bad.max_steps = -2;
  EXPECT_NE(saga::testing::error_message([&] { saga::train::train(bad); }).find("--max-steps"), std::string::npos);
}

TEST(Trainer, ManifestRecordsTheObjectiveAndResumeRefusesAnother) {
  const std::string run = temp_dir("g");
  TrainConfig first = tiny();
  first.epochs = 1;
  CostWeights w;
  w.ceiling_m = 3.5;
  w.goal = 0.25;
  train({}, first, w, {}, dataset(), run, false, "test");
  // The manifest says what the weights were trained for.
  const YAML::Node m = YAML::LoadFile(run + "/manifest.yaml");
  ASSERT_TRUE(m["objective"]) << "manifest has no objective block";
  EXPECT_DOUBLE_EQ(m["objective"]["cost"]["ceiling_m"].as<double>(), 3.5);
  EXPECT_DOUBLE_EQ(m["objective"]["cost"]["goal"].as<double>(), 0.25);
  EXPECT_EQ(m["objective"]["train"]["batch_size"].as<int>(), first.batch_size);
  EXPECT_DOUBLE_EQ(m["objective"]["cost"]["goal_lateral"].as<double>(), 0.5);
  EXPECT_DOUBLE_EQ(m["objective"]["augment"]["goal_pull_min_m"].as<double>(), 0.0);
  EXPECT_DOUBLE_EQ(m["objective"]["augment"]["goal_length_m"].as<double>(), AugmentConfig{}.goal_length_m);
  // Resuming with another objective (here the default ceiling) is refused and names both.
  try {
    train({}, tiny(), {}, {}, dataset(), run, true, "test");
    FAIL() << "a resume with another cost was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ceiling_m: 3.5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("ceiling_m: 0"), std::string::npos) << e.what();
  }
  // A longer run (more epochs) with the same objective resumes.
  EXPECT_NO_THROW(train({}, tiny(), w, {}, dataset(), run, true, "test"));
}

TEST(Trainer, InitFromStartsFromAModelsWeights) {
  // One epoch from a trained model's weights: the first logged loss is that of the model, far
  // below a fresh run's, and the manifest records where it started.
  const std::string base = temp_dir("i0"), tuned = temp_dir("i1"), fresh = temp_dir("i2");
  train({}, tiny(), {}, {}, dataset(), base, false, "test");
  TrainConfig t = tiny();
  t.epochs = 1;
  t.seed = 11;  // another initialisation seed: moot once the weights are copied
  t.init_from = base + "/model.pt";
  train({}, t, {}, {}, dataset(), tuned, false, "test");
  TrainConfig f = t;
  f.init_from.clear();
  train({}, f, {}, {}, dataset(), fresh, false, "test");
  const auto first_val_loss = [](const std::string& run) {
    std::ifstream log(run + "/log.csv");
    std::string line;
    while (std::getline(log, line))
      if (line.find(",val,") != std::string::npos) {
        std::stringstream ls(line);
        std::string cell;
        for (int c = 0; c < 5; ++c) std::getline(ls, cell, ',');
        return std::stod(cell);
      }
    return -1.0;
  };
  const double base_loss = first_val_loss(base);  // after its first of two epochs
  EXPECT_LT(first_val_loss(tuned), first_val_loss(fresh));
  EXPECT_LT(first_val_loss(tuned), base_loss);  // a third epoch on the same data
  const YAML::Node m = YAML::LoadFile(tuned + "/manifest.yaml");
  EXPECT_EQ(m["objective"]["train"]["init_from"].as<std::string>(), t.init_from);
  EXPECT_FALSE(YAML::LoadFile(fresh + "/manifest.yaml")["objective"]["train"]["init_from"]);
  // With a learning rate too small to move a float, the run ends with the model's weights exactly.
  TrainConfig still = t;
  still.learning_rate = 1e-30;
  const std::string copy = temp_dir("i5");
  train({}, still, {}, {}, dataset(), copy, false, "test");
  const auto wb = weights_of(base + "/model.pt"), wc = weights_of(copy + "/model.pt");
  ASSERT_EQ(wb.size(), wc.size());
  for (size_t i = 0; i < wb.size(); ++i) ASSERT_TRUE(torch::equal(wb[i], wc[i])) << "parameter " << i;
  // A missing file and another architecture are named.
  TrainConfig missing = t;
  missing.init_from = base + "/nope.pt";
  try {
    train({}, missing, {}, {}, dataset(), temp_dir("i3"), false, "test");
    FAIL() << "a missing init model was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nope.pt"), std::string::npos) << e.what();
  }
  model::ModelConfig yopo;
  yopo.arch = model::Arch::kYopo;
  try {
    train(yopo, t, {}, {}, dataset(), temp_dir("i4"), false, "test");
    FAIL() << "an init model of another architecture was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("another architecture"), std::string::npos) << e.what();
  }
}

TEST(Trainer, CosineScheduleResumesExactlyButCannotBeLengthened) {
  const std::string a = temp_dir("cos_a"), b = temp_dir("cos_b"), c = temp_dir("cos_c"), d = temp_dir("cos_d");
  TrainConfig cos = tiny();
  cos.lr_schedule = "cosine";
  train({}, cos, {}, {}, dataset(), a, false, "test");
  EXPECT_EQ(YAML::LoadFile(a + "/manifest.yaml")["objective"]["train"]["lr_schedule"].as<std::string>(), "cosine");
  // The schedule changes the result.
  train({}, tiny(), {}, {}, dataset(), c, false, "test");
  const auto wa = weights_of(a + "/model.pt"), wc = weights_of(c + "/model.pt");
  bool differs = false;
  for (size_t i = 0; i < wa.size(); ++i) differs = differs || !torch::equal(wa[i], wc[i]);
  EXPECT_TRUE(differs);
  // Killed after step 5 (its last checkpoint is from step 3), then resumed: the same weights as
  // the run in one go, the learning rate following the same schedule.
  EXPECT_THROW(train({}, cos, {}, {}, dataset(), b, false, "test",
                     [](const TrainProgress& p) {
                       if (p.step == 5) throw std::runtime_error("killed");
                     }),
               std::runtime_error);
  train({}, cos, {}, {}, dataset(), b, true, "test");
  const auto wb = weights_of(b + "/model.pt");
  for (size_t i = 0; i < wa.size(); ++i) ASSERT_TRUE(torch::equal(wa[i], wb[i])) << "parameter " << i;
  // A cosine run cannot be lengthened: its schedule was laid out for its epochs.
  TrainConfig one = cos;
  one.epochs = 1;
  train({}, one, {}, {}, dataset(), d, false, "test");
  try {
    train({}, cos, {}, {}, dataset(), d, true, "test");
    FAIL() << "a cosine run of 1 epoch was lengthened to 2";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("lr_schedule_epochs: 1"), std::string::npos) << e.what();
  }
}

TEST(Trainer, BadInputNamesTheProblem) {
  model::ModelConfig wrong;
  wrong.input_width = 320;
  wrong.input_height = 192;
  wrong.lattice.rows = 6;
  wrong.lattice.cols = 10;
  try {
    train(wrong, tiny(), {}, {}, dataset(), temp_dir("e"), false, "test");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("160x96"), std::string::npos) << e.what();
  }
  EXPECT_THROW(train({}, tiny(), {}, {}, temp_dir("none"), temp_dir("f"), false, "test"), Error);
  EXPECT_FALSE(fs::exists(temp_dir("f")));
}

// A model file copied over a checkpoint, a checkpoint of the right layout with NaN weights, and a
// bad --init model: each a saga::Error naming the file, and no half-made run folder.
TEST(Trainer, ForeignAndCorruptCheckpointsAreNamed) {
  const std::string run = temp_dir("ckpt");
  TrainConfig one = tiny();
  one.epochs = 1;
  train({}, one, {}, {}, dataset(), run, false, "test");
  const auto message = [&] {
    try {
      train({}, tiny(), {}, {}, dataset(), run, true, "test");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("<no error>");
  };
  fs::copy_file(run + "/model.pt", run + "/checkpoint.pt", fs::copy_options::overwrite_existing);
  EXPECT_NE(message().find("is not a saga training checkpoint"), std::string::npos) << message();
  // A model file whose weights are NaN, as an --init source.
  auto loaded = model::load_model(run + "/model.pt");
  {
    torch::NoGradGuard no_grad;
    loaded.net->parameters().front().fill_(std::numeric_limits<float>::quiet_NaN());
  }
  model::save_model(loaded.net, run + "/nan.pt");
  TrainConfig init = tiny();
  init.init_from = run + "/nan.pt";
  const std::string fresh = temp_dir("ckpt_fresh");
  try {
    train({}, init, {}, {}, dataset(), fresh, false, "test");
    FAIL() << "NaN weights accepted as --init";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nan.pt"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(fresh));
}

}  // namespace
}  // namespace saga::train
