// train.precision (saga/train/precision.hpp): the names, the refusal without bfloat16
// instructions, the bfloat16 copy, the bf16 step's gradient beside fp32's, and a bf16 run.
#include <gtest/gtest.h>
#include <torch/torch.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <map>
#include <iostream>

#include "saga/core/config.hpp"
#include "saga/core/error.hpp"
#include "saga/model/networks.hpp"
#include "saga/train/cost.hpp"
#include "saga/train/dataset.hpp"
#include "saga/train/precision.hpp"
#include "saga/train/trainer.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"
#include "support/error_message.hpp"
#include "support/temp_dir.hpp"
#include "support/weights.hpp"

namespace saga::train {
namespace {

using saga::testing::error_message;

TEST(Precision, NamesAreFp32AndBf16AndAnythingElseIsRefusedByName) {
  EXPECT_EQ(parse_precision("fp32"), Precision::kFp32);
  EXPECT_EQ(parse_precision("bf16"), Precision::kBf16);
  EXPECT_STREQ(to_string(Precision::kBf16), "bf16");
  EXPECT_STREQ(to_string(Precision::kFp32), "fp32");
  for (const char* bad : {"fp16", "BF16", "", "bfloat16"}) {
    const std::string m = error_message([&] { parse_precision(bad); });
    EXPECT_NE(m.find("fp32 or bf16"), std::string::npos) << bad << ": " << m;
    EXPECT_NE(m.find(std::string("'") + bad + "'"), std::string::npos) << m;
  }
  const std::string m =
      error_message([] { read_train_config(Config::from_string("train: {precision: fp16}", "t.yaml")); });
  EXPECT_NE(m.find("'fp16'"), std::string::npos) << m;
  EXPECT_EQ(read_train_config(Config::from_string("train: {precision: bf16}", "t")).precision, "bf16");
}

TEST(Precision, Bf16WithoutTheInstructionsIsRefusedByName) {
  const std::string m = error_message([] { require_precision(Precision::kBf16, ""); });
  EXPECT_NE(m.find("AVX512_BF16"), std::string::npos) << m;
  EXPECT_NE(m.find("train.precision: fp32"), std::string::npos) << m;
  EXPECT_EQ(error_message([] { require_precision(Precision::kFp32, ""); }), "");
  EXPECT_EQ(error_message([] { require_precision(Precision::kBf16, "AVX512_BF16"); }), "");
  // What this CPU reports is one of the names, or none.
  const std::string here = cpu_bf16_instructions();
  EXPECT_TRUE(here.empty() || here == "AVX512_BF16" || here == "AMX-BF16" || here == "AVX512_BF16 + AMX-BF16") << here;
}

// The copy runs in bfloat16 on the master's weights, hands back fp32 gradients and batch-norm
// statistics, and leaves the master's weights alone.
TEST(Precision, TheBf16CopyRunsOnTheMastersWeightsAndHandsBackFp32) {
  torch::manual_seed(0);
  model::ModelConfig c;
  auto master = model::make_network(c);
  master->train();
  Bf16Step step(master, c);
  const auto depth = torch::rand({4, 1, c.input_height, c.input_width}) * 5, obs = torch::rand({4, 9}) - 0.5;
  std::vector<torch::Tensor> before;
  for (const auto& p : master->parameters()) before.push_back(p.detach().clone());
  std::map<std::string, torch::Tensor> buffers_before;
  for (const auto& b : master->named_buffers()) buffers_before[b.key()] = b.value().clone();
  model::NetOutput out = step.forward(depth, obs);
  EXPECT_EQ(out.u.scalar_type(), torch::kFloat);
  EXPECT_EQ(out.score.scalar_type(), torch::kFloat);
  (out.u.square().sum() + out.score.sum()).backward();
  step.to_master();
  size_t k = 0;
  for (const auto& p : master->parameters()) {
    EXPECT_EQ(p.scalar_type(), torch::kFloat);
    EXPECT_TRUE(torch::equal(p, before[k++])) << "the copy changed a master weight";
    ASSERT_TRUE(p.grad().defined());
    EXPECT_EQ(p.grad().scalar_type(), torch::kFloat);
  }
  // The running statistics moved by fp32's own update (the copy's batch norms are fp32: two
  // more steps keep them equal to an fp32 update of the same batch statistics, which bfloat16's
  // 8 bits would not); the batch counter stays an integer and counts; the constant tables (the
  // anchors' angles, the rotations) are not written back at all.
  step.forward(depth, obs);
  step.to_master();
  int norms = 0, tables = 0;
  for (const auto& b : master->named_buffers()) {
    const torch::Tensor& was = buffers_before.at(b.key());
    EXPECT_EQ(b.value().scalar_type(), was.scalar_type()) << b.key();
    if (b.key().find("num_batches_tracked") != std::string::npos) {
      EXPECT_EQ(b.value().item<std::int64_t>(), 2) << b.key();
    } else if (b.key().find("running_") != std::string::npos) {
      ++norms;
      EXPECT_FALSE(torch::equal(b.value(), was)) << b.key() << " did not move";
    } else {
      ++tables;
      EXPECT_TRUE(torch::equal(b.value(), was)) << b.key() << ", a constant, was written back";
    }
  }
  EXPECT_GT(norms, 0);
  EXPECT_GT(tables, 0) << "SAGA's anchor tables are in the test";
  // The master's outputs in fp32 are the copy's to bfloat16's rounding.
  master->eval();
  const auto ref = master->forward(depth, obs);
  const auto low = step.forward(depth, obs);
  EXPECT_LT((low.u - ref.u).abs().max().item<double>(), 0.1) << "u is in [-1, 1]";
  EXPECT_GT((low.u - ref.u).abs().max().item<double>(), 0.0) << "the copy ran in fp32";
}

// One training step's loss and gradient of every weight, from the same seeded network and batch.
struct StepResult {
  double loss = 0;
  torch::Tensor gradient;  // all weights' gradients, flattened and joined
};

StepResult one_step(model::Arch arch, Precision p) {
  torch::manual_seed(0);
  model::ModelConfig c;
  c.arch = arch;
  auto net = model::make_network(c);
  net->train();
  world::PillarsConfig pc;
  pc.x_min = -10, pc.x_max = 10, pc.y_min = -10, pc.y_max = 10, pc.start_x = -8, pc.goal_x = 8;
  pc.start_goal_y_range = 2;
  world::EsdfConfig ec;
  ec.resolution_m = 0.2;
  const EsdfBank bank({world::EsdfGrid::build(world::GeometricWorld(world::generate_pillars(pc, 1)), ec)});
  torch::manual_seed(1);
  const int B = 8;
  const auto depth = torch::rand({B, 1, c.input_height, c.input_width}) * 5, obs = torch::rand({B, 9}) - 0.5;
  CostInputs in;
  in.velocity = torch::rand({B, 3});
  in.acceleration = torch::rand({B, 3});
  in.goal = torch::rand({B, 3}) * 10 + 1;
  in.R_wb = torch::eye(3).expand({B, 3, 3}).contiguous();
  in.position = torch::rand({B, 3}) * 4;
  in.map_index = torch::zeros({B}, torch::kInt64);
  std::unique_ptr<Bf16Step> low;
  if (p == Precision::kBf16) low = std::make_unique<Bf16Step>(net, c);
  const model::NetOutput out = low ? low->forward(depth, obs) : net->forward(depth, obs);
  const LossTerms l = planner_loss(out.u, out.score, in, bank, c.lattice, c.limits, {});
  l.loss.backward();
  if (low) low->to_master();
  std::vector<torch::Tensor> g;
  for (const auto& w : net->parameters())
    if (w.grad().defined()) g.push_back(w.grad().flatten());
  return {l.loss.item<double>(), torch::cat(g)};
}

// The bf16 step is fp32's within rounding: the same loss to a few per cent and a gradient
// pointing the same way (the measure on the compact backbone: cosine 0.9996).
TEST(Precision, ABf16StepsGradientIsFp32sWithinRounding) {
  for (const model::Arch arch : {model::Arch::kSaga, model::Arch::kYopo}) {
    const StepResult f = one_step(arch, Precision::kFp32), b = one_step(arch, Precision::kBf16);
    ASSERT_EQ(f.gradient.numel(), b.gradient.numel());
    const double cosine =
        (f.gradient * b.gradient).sum().item<double>() / (f.gradient.norm().item<double>() * b.gradient.norm().item<double>());
    std::cout << model::to_string(arch) << ": gradient cosine " << cosine << ", loss " << b.loss << " (fp32 " << f.loss << ")\n";
    EXPECT_GT(cosine, 0.99) << model::to_string(arch);
    EXPECT_NEAR(b.loss, f.loss, 0.03 * std::abs(f.loss)) << model::to_string(arch);
    EXPECT_GT((f.gradient - b.gradient).abs().max().item<double>(), 0.0) << "the bf16 step ran in fp32";
  }
}

// A bf16 run: its manifest and objective say so, and resuming it in fp32 is refused by name.
TEST(Precision, ABf16RunSaysSoAndResumesOnlyInBf16) {
  if (cpu_bf16_instructions().empty()) GTEST_SKIP() << "this CPU has no bfloat16 instructions";
  const std::string data = saga::testing::temp_dir("precision-data", /*create=*/false);
  DatasetConfig dc;
  dc.maps = 1;
  dc.samples_per_map = 24;
  dc.map_size_x_m = 20;
  dc.map_size_y_m = 20;
  dc.pose_margin_m = 3;
  generate_dataset(dc, {}, data);
  TrainConfig t;
  t.epochs = 1;
  t.batch_size = 8;
  t.threads = 1;
  t.seed = 3;
  t.precision = "bf16";
  const std::string run = saga::testing::temp_dir("precision-run", /*create=*/false);
  TrainJob job{{}, t, {}, {}, data, run, false, "test"};
  const TrainSummary s = train(job);
  EXPECT_TRUE(std::isfinite(s.final_val_loss));
  const YAML::Node m = YAML::LoadFile(run + "/manifest.yaml");
  EXPECT_EQ(m["precision"].as<std::string>(), "bf16");
  EXPECT_EQ(m["objective"]["train"]["precision"].as<std::string>(), "bf16");
  // Stopped by a step budget and resumed (the copy is made again from the checkpoint's fp32
  // weights): the weights of the run in one go, bit for bit. The copy is what ran: the weights
  // differ from an fp32 run's.
  const std::string parts = saga::testing::temp_dir("precision-parts", /*create=*/false);
  for (int k = 0; k < 4; ++k) {
    TrainJob part{{}, t, {}, {}, data, parts, k > 0, "test"};
    part.max_steps = 1;
    if (!train(part).stopped) break;
  }
  const auto whole = saga::testing::weights_of(run + "/model.pt"), resumed = saga::testing::weights_of(parts + "/model.pt");
  ASSERT_EQ(whole.size(), resumed.size());
  for (size_t i = 0; i < whole.size(); ++i) ASSERT_TRUE(torch::equal(whole[i], resumed[i])) << "parameter " << i;
  TrainConfig f = t;
  f.precision = "fp32";
  const std::string fp32 = saga::testing::temp_dir("precision-fp32", /*create=*/false);
  train(TrainJob{{}, f, {}, {}, data, fp32, false, "test"});
  const auto w32 = saga::testing::weights_of(fp32 + "/model.pt");
  bool differ = false;
  for (size_t i = 0; i < whole.size(); ++i) differ = differ || !torch::equal(whole[i], w32[i]);
  EXPECT_TRUE(differ) << "the bf16 run's weights are the fp32 run's";
  // Resuming it in fp32 is refused, naming the precision.
  job.train.precision = "fp32";
  job.train.epochs = 2;
  job.resume = true;
  const std::string e = error_message([&] { train(job); });
  EXPECT_NE(e.find("precision: bf16"), std::string::npos) << e;
}

}  // namespace
}  // namespace saga::train
