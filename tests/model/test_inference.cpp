// The inference form (saga/model/inference.hpp) against the trainable form, and its packed linear
// kernel (src/model/kernels.hpp) against a double-precision dot product, on every instruction set
// this CPU runs.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "model/kernels.hpp"
#include "saga/core/error.hpp"
#include "saga/model/batch_norm.hpp"
#include "saga/model/convert.hpp"
#include "saga/model/inference.hpp"
#include "saga/model/model_file.hpp"
#include "saga/model/networks.hpp"
#include "saga/world/camera.hpp"
#include "saga/world/generators.hpp"
#include "saga/world/geometric_world.hpp"

namespace saga::model {
namespace {

using kernels::Isa;

std::vector<Isa> isas() {
  std::vector<Isa> v;
  for (Isa i : {Isa::kScalar, Isa::kAvx2, Isa::kAvx512})
    if (kernels::supported(i)) v.push_back(i);
  return v;
}

TEST(PackedLinear, MatchesADoubleDotProductOverSeededSizesAndStrides) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> uni(-1.0f, 1.0f);
  const auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  for (int trial = 0; trial < 150; ++trial) {
    const int rows = pick(1, 40), in = pick(1, 300), out = pick(1, 70);
    const int ldx = in + pick(0, 3), ldy = out + pick(0, 3);
    const bool relu = trial % 2 == 1, has_bias = trial % 3 != 0;
    std::vector<float> w(static_cast<size_t>(out) * in), b(static_cast<size_t>(out)), x(static_cast<size_t>(rows) * ldx);
    for (auto* v : {&w, &b, &x})
      for (float& e : *v) e = uni(rng);
    const kernels::PackedLinear lin(w.data(), has_bias ? b.data() : nullptr, out, in);
    for (Isa isa : isas()) {
      const float sentinel = 12345.0f;  // the padding columns of y must stay untouched
      std::vector<float> y(static_cast<size_t>(rows) * ldy, sentinel);
      lin.run(x.data(), rows, ldx, y.data(), ldy, relu, isa);
      for (int r = 0; r < rows; ++r) {
        for (int n = 0; n < ldy; ++n) {
          const float got = y[static_cast<size_t>(r) * ldy + n];
          if (n >= out) {
            ASSERT_EQ(got, sentinel) << kernels::to_string(isa) << " wrote past the row at column " << n;
            continue;
          }
          double s = has_bias ? b[static_cast<size_t>(n)] : 0.0, mag = std::abs(s);
          for (int k = 0; k < in; ++k) {
            s += static_cast<double>(x[static_cast<size_t>(r) * ldx + k]) * w[static_cast<size_t>(n) * in + k];
            mag += std::abs(static_cast<double>(x[static_cast<size_t>(r) * ldx + k]) * w[static_cast<size_t>(n) * in + k]);
          }
          if (relu) s = std::max(s, 0.0);
          ASSERT_NEAR(got, s, 1e-6 * mag + 1e-6)
              << kernels::to_string(isa) << " trial " << trial << ": " << rows << "x" << in << " -> " << out << " at (" << r
              << ", " << n << ")";
        }
      }
    }
  }
}

TEST(PackedLinear, AnUnsupportedInstructionSetIsAnErrorNotAFault) {
  const float w = 1.0f;
  const kernels::PackedLinear lin(&w, nullptr, 1, 1);
  float y = 0.0f;
  for (Isa isa : {Isa::kAvx2, Isa::kAvx512})
    if (!kernels::supported(isa)) EXPECT_THROW(lin.run(&w, 1, 1, &y, 1, false, isa), Error);
  EXPECT_THROW(kernels::PackedLinear(&w, nullptr, 0, 1), Error);
}

// Batch-norm statistics away from the initial (0, 1), so that folding them is exercised.
void randomise_batch_norm(PlannerNetImpl& net, std::uint64_t seed) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(seed);
  for (const auto& m : net.modules(/*include_self=*/false)) {
    if (auto* bn = m->as<saga::model::BatchNormImpl>()) {
      bn->running_mean.copy_(torch::randn_like(bn->running_mean) * 0.2);
      bn->running_var.copy_(torch::rand_like(bn->running_var) * 1.5 + 0.5);
      bn->weight.copy_(torch::rand_like(bn->weight) + 0.5);
      bn->bias.copy_(torch::randn_like(bn->bias) * 0.1);
    }
  }
}

torch::Tensor rendered_depths(int count, const ModelConfig& mc, std::uint64_t seed) {
  auto t = torch::empty({count, 1, mc.input_height, mc.input_width}, torch::kFloat32);
  const world::DepthCamera camera;  // 160 x 96, the networks' input
  for (int i = 0; i < count; ++i) {
    const world::GeometricWorld w(world::generate_pillars({}, seed + static_cast<std::uint64_t>(i)));
    Pose p;
    p.position = w.spec().start + Vec3(3.0 * i, 0.5 * i, 0.0);
    const world::DepthImage d = camera.render(w, p);
    depth_into_tensor(d.depth.data(), d.width, d.height, mc.max_depth_m, t[i].data_ptr<float>());
  }
  return t;
}

struct Diff {
  double u = 0, score = 0;
};

Diff compare(PlannerNetImpl& net, InferenceNet& fast, const torch::Tensor& depth, const torch::Tensor& obs) {
  torch::NoGradGuard no_grad;
  const NetOutput a = net.forward(depth, obs);
  const NetOutput b = fast.forward(depth, obs);
  return {(a.u - b.u).abs().max().item<double>(), (a.score - b.score).abs().max().item<double>()};
}

TEST(InferenceForm, EqualsTheTrainableFormWithin1e5ForEveryArchitecture) {
  struct Case {
    Arch arch;
    BackboneKind backbone;
  };
  const Case cases[] = {{Arch::kSaga, BackboneKind::kCompact},     {Arch::kSagaNoPpe, BackboneKind::kCompact},
                        {Arch::kYopo, BackboneKind::kCompact},     {Arch::kSaga, BackboneKind::kResNet14},
                        {Arch::kYopo, BackboneKind::kResNet18}};
  for (const Case& c : cases) {
    ModelConfig mc;
    mc.arch = c.arch;
    mc.backbone = c.backbone;
    mc.seed = 5;
    PlannerNet net = make_network(mc);
    randomise_batch_norm(*net, 9);
    net->eval();
    InferenceNet fast(*net);
    const std::string what = to_string(c.arch) + "/" + to_string(c.backbone);
    torch::manual_seed(3);
    for (int batch : {1, 3, 16}) {
      const auto obs = torch::rand({batch, 9}) * 2 - 1;
      const Diff random = compare(*net, fast, torch::rand({batch, 1, mc.input_height, mc.input_width}), obs);
      EXPECT_LE(random.u, 1e-5) << what << " batch " << batch << " (random depth)";
      EXPECT_LE(random.score, 1e-5) << what << " batch " << batch << " (random depth)";
      const Diff rendered = compare(*net, fast, rendered_depths(batch, mc, 40), obs);
      EXPECT_LE(rendered.u, 1e-5) << what << " batch " << batch << " (rendered depth)";
      EXPECT_LE(rendered.score, 1e-5) << what << " batch " << batch << " (rendered depth)";
    }
    EXPECT_NE(fast.describe().find("folded"), std::string::npos) << fast.describe();
  }
}

TEST(InferenceForm, EqualsTheTrainableFormForTheShippedModels) {
  const std::filesystem::path dir = SAGA_TEST_MODELS_DIR;
  int checked = 0;
  for (const char* name : {"saga.pt", "saga-noppe.pt", "yopo.pt"}) {
    if (!std::filesystem::exists(dir / name)) continue;
    LoadedModel m = load_model((dir / name).string());
    m.net->eval();
    InferenceNet fast(*m.net);
    const ModelConfig& mc = m.net->config();
    torch::manual_seed(4);
    for (int batch : {1, 16}) {
      const auto obs = torch::rand({batch, 9}) * 2 - 1;
      const Diff d = compare(*m.net, fast, rendered_depths(batch, mc, 70), obs);
      EXPECT_LE(d.u, 1e-5) << name << " batch " << batch;
      EXPECT_LE(d.score, 1e-5) << name << " batch " << batch;
    }
    ++checked;
  }
  EXPECT_EQ(checked, 3) << "models/ should hold the three shipped models";
}

// What a flight sees of the change: the candidate the planner picks. Over seeded benchmark-like
// frames and states, both forms choose the same anchor wherever the two best scores are more
// than 1e-5 apart (closer than that, float rounding may order them either way).
TEST(InferenceForm, ChoosesTheSameAnchorAsTheTrainableFormOnSeededFrames) {
  const std::filesystem::path file = std::filesystem::path(SAGA_TEST_MODELS_DIR) / "saga.pt";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " not found";
  LoadedModel m = load_model(file.string());
  m.net->eval();
  InferenceNet fast(*m.net);
  const ModelConfig& mc = m.net->config();
  const world::DepthCamera camera;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  int same = 0, ties = 0, frames = 0;
  for (std::uint64_t map = 0; map < 10; ++map) {
    const world::GeometricWorld w(world::generate_pillars({}, 300 + map));
    for (int k = 0; k < 12; ++k, ++frames) {
      Pose p;
      p.position = w.spec().start + Vec3(4.0 * k, 3.0 * uni(rng), 0.3 * uni(rng));
      p.yaw_rad = 0.4 * uni(rng);
      const world::DepthImage d = camera.render(w, p);
      auto depth = torch::empty({1, 1, mc.input_height, mc.input_width});
      depth_into_tensor(d.depth.data(), d.width, d.height, mc.max_depth_m, depth.data_ptr<float>());
      const auto obs = torch::rand({1, 9}) * 2 - 1;
      NetOutput a;
      {
        torch::NoGradGuard no_grad;
        a = m.net->forward(depth, obs);
      }
      const NetOutput b = fast.forward(depth, obs);
      const auto sorted = std::get<0>(a.score[0].sort());
      if (sorted[1].item<double>() - sorted[0].item<double>() <= 1e-5) {
        ++ties;
        continue;
      }
      same += a.score[0].argmin().item<int64_t>() == b.score[0].argmin().item<int64_t>();
    }
  }
  EXPECT_EQ(same, frames - ties) << ties << " near-ties of " << frames << " frames";
  EXPECT_LT(ties, frames / 4);
}

TEST(InferenceForm, IsASnapshotRepeatsItselfAndChecksShapes) {
  ModelConfig mc;
  mc.seed = 8;
  PlannerNet net = make_network(mc);
  net->eval();
  InferenceNet fast(*net);
  const auto depth = torch::rand({1, 1, mc.input_height, mc.input_width});
  const auto obs = torch::rand({1, 9});
  const NetOutput first = fast.forward(depth, obs);
  {
    torch::NoGradGuard no_grad;
    for (auto& p : net->parameters()) p.mul_(0.5);  // training on does not reach the snapshot
  }
  const NetOutput again = fast.forward(depth, obs);
  EXPECT_TRUE(torch::equal(first.u, again.u));
  EXPECT_TRUE(torch::equal(first.score, again.score));
  EXPECT_THROW(fast.forward(torch::rand({1, 1, 90, 160}), obs), Error);
  EXPECT_THROW(fast.forward(depth, torch::rand({2, 9})), Error);
  EXPECT_THROW(fast.forward(depth, torch::rand({1, 8})), Error);
}

}  // namespace
}  // namespace saga::model
