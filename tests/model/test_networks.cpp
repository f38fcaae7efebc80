#include <gtest/gtest.h>

#include "support/temp_dir.hpp"

#include <filesystem>
#include <fstream>

#include "saga/core/error.hpp"
#include "saga/model/batch_norm.hpp"
#include "saga/model/conv.hpp"
#include "saga/model/model_file.hpp"
#include "saga/model/networks.hpp"

namespace saga::model {
namespace {

ModelConfig config_for(Arch arch, BackboneKind bb = BackboneKind::kCompact, std::uint64_t seed = 1) {
  ModelConfig c;
  c.arch = arch;
  c.backbone = bb;
  c.seed = seed;
  return c;
}

using saga::testing::temp_dir;

TEST(Networks, OutputShapesForEveryArchitectureAndBackbone) {
  torch::NoGradGuard no_grad;
  for (Arch a : {Arch::kSaga, Arch::kSagaNoPpe, Arch::kYopo}) {
    for (BackboneKind b : {BackboneKind::kCompact, BackboneKind::kResNet14, BackboneKind::kResNet18}) {
      PlannerNet net = make_network(config_for(a, b));
      net->eval();
      const NetOutput out = net->forward(torch::rand({2, 1, 96, 160}), torch::rand({2, 9}));
      EXPECT_EQ(out.u.sizes(), (std::vector<int64_t>{2, 15, 9})) << to_string(a) << " " << to_string(b);
      EXPECT_EQ(out.score.sizes(), (std::vector<int64_t>{2, 15}));
      EXPECT_LE(out.u.abs().max().item<float>(), 1.0f);
      EXPECT_GE(out.score.min().item<float>(), 0.0f);
      EXPECT_GT(net->macs(), 1000000);
    }
  }
}

TEST(Networks, BadShapesAreErrors) {
  ModelConfig c = config_for(Arch::kSaga);
  c.input_width = 128;  // 4 columns at stride 32, lattice has 5
  try {
    PlannerNet net(c);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("lattice"), std::string::npos) << e.what();
  }
  PlannerNet net = make_network(config_for(Arch::kSaga));
  EXPECT_THROW(net->forward(torch::rand({1, 1, 90, 160}), torch::rand({1, 9})), Error);
  EXPECT_THROW(net->forward(torch::rand({1, 1, 96, 160}), torch::rand({2, 9})), Error);
  ModelConfig h = config_for(Arch::kSaga);
  h.heads = 7;
  EXPECT_THROW(PlannerNet{h}, Error);
}

TEST(Networks, SameSeedSameWeightsAndOutputs) {
  torch::NoGradGuard no_grad;
  PlannerNet a = make_network(config_for(Arch::kSaga, BackboneKind::kCompact, 5));
  PlannerNet b = make_network(config_for(Arch::kSaga, BackboneKind::kCompact, 5));
  PlannerNet c = make_network(config_for(Arch::kSaga, BackboneKind::kCompact, 6));
  const auto pa = a->parameters(), pb = b->parameters(), pc = c->parameters();
  ASSERT_EQ(pa.size(), pb.size());
  bool all_equal_c = true;
  for (size_t i = 0; i < pa.size(); ++i) {
    EXPECT_TRUE(torch::equal(pa[i], pb[i]));
    all_equal_c = all_equal_c && torch::equal(pa[i], pc[i]);
  }
  EXPECT_FALSE(all_equal_c);
  a->eval();
  b->eval();
  const auto x = torch::rand({1, 1, 96, 160}), o = torch::rand({1, 9});
  EXPECT_TRUE(torch::equal(a->forward(x, o).score, b->forward(x, o).score));
}

TEST(Networks, SaveLoadGivesIdenticalOutputs) {
  torch::NoGradGuard no_grad;
  const std::string dir = temp_dir();
  for (Arch arch : {Arch::kSaga, Arch::kYopo}) {
    PlannerNet net = make_network(config_for(arch, BackboneKind::kCompact, 3));
    // Move the batch-norm statistics off their defaults so that buffers are checked too.
    net->train();
    net->forward(torch::rand({4, 1, 96, 160}), torch::rand({4, 9}));
    net->eval();
    save_model(net, dir + "/m.pt", "note: test");
    LoadedModel back = load_model(dir + "/m.pt");
    EXPECT_EQ(back.metadata_yaml, "note: test");
    EXPECT_EQ(back.net->config().arch, arch);
    const auto x = torch::rand({2, 1, 96, 160}), o = torch::rand({2, 9});
    const NetOutput p = net->forward(x, o), q = back.net->forward(x, o);
    EXPECT_TRUE(torch::equal(p.u, q.u));
    EXPECT_TRUE(torch::equal(p.score, q.score));
  }
}

TEST(Networks, BadModelFilesNameTheProblem) {
  const std::string dir = temp_dir();
  auto message = [](const std::string& path) {
    try {
      load_model(path, "saga train ...");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("<no error>");
  };
  EXPECT_NE(message(dir + "/none.pt").find("saga train ..."), std::string::npos);
  std::ofstream(dir + "/text.pt") << "not a model";
  EXPECT_NE(message(dir + "/text.pt").find("text.pt"), std::string::npos);
  PlannerNet net = make_network(config_for(Arch::kSaga));
  save_model(net, dir + "/full.pt");
  std::ifstream in(dir + "/full.pt", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(dir + "/cut.pt", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  EXPECT_NE(message(dir + "/cut.pt"), "<no error>");
  // A LibTorch archive that is not a saga model.
  torch::serialize::OutputArchive foreign;
  foreign.write("x", torch::ones({3}));
  foreign.save_to(dir + "/foreign.pt");
  EXPECT_NE(message(dir + "/foreign.pt").find("not a saga model"), std::string::npos);
}

// Self-attention without positional encoding is permutation-equivariant over tokens; with PPE the
// tokens know their anchors and a permutation changes the result.
TEST(Networks, PermutationEquivarianceOnlyWithoutPpe) {
  torch::NoGradGuard no_grad;
  const auto tokens = torch::randn({1, 15, 256}), o = torch::randn({1, 9});
  const auto perm = torch::randperm(15, torch::kLong);
  for (Arch arch : {Arch::kSagaNoPpe, Arch::kSaga}) {
    PlannerNet net = make_network(config_for(arch, BackboneKind::kCompact, 9));
    net->eval();
    const NetOutput a = net->forward_tokens(tokens, o);
    const NetOutput b = net->forward_tokens(tokens.index_select(1, perm), o);
    const bool equivariant = torch::allclose(a.score.index_select(1, perm), b.score, 1e-5, 1e-6) &&
                             torch::allclose(a.u.index_select(1, perm), b.u, 1e-5, 1e-6);
    EXPECT_EQ(equivariant, arch == Arch::kSagaNoPpe) << to_string(arch);
  }
}

TEST(Networks, AttentionCouplesAnchorsYopoDoesNot) {
  torch::NoGradGuard no_grad;
  for (Arch arch : {Arch::kSaga, Arch::kYopo}) {
    PlannerNet net = make_network(config_for(arch, BackboneKind::kCompact, 4));
    net->eval();
    const int C = net->backbone()->out_channels();
    auto f = torch::randn({1, C, 3, 5});
    const auto o = torch::randn({1, 9});
    const NetOutput a = net->forward_features(f, o);
    auto g = f.clone();
    g.index_put_({0, torch::indexing::Slice(), 1, 2}, torch::randn({C}));  // anchor (1, 2) only
    const NetOutput b = net->forward_features(g, o);
    const auto diff = (a.score - b.score).abs().squeeze(0);
    EXPECT_GT(diff[7].item<float>(), 0.0f);  // the changed anchor itself
    auto others = torch::cat({diff.narrow(0, 0, 7), diff.narrow(0, 8, 7)});
    if (arch == Arch::kYopo) {
      EXPECT_EQ(others.max().item<float>(), 0.0f);
    } else {
      EXPECT_GT(others.min().item<float>(), 0.0f) << "every other anchor's score moves";
    }
  }
}

// The fused batch norm + ReLU of training (train.fused_norm) against LibTorch's batch_norm then
// relu, over seeded random shapes, scales and offsets (many negative pre-activations, so that the
// mask matters): outputs, the input's and parameters' gradients, and the running statistics.
TEST(BatchNorm, FusedReluEqualsLibTorchsBatchNormThenRelu) {
  torch::manual_seed(5);
  for (int trial = 0; trial < 12; ++trial) {
    const auto dims = torch::randint(1, 9, {4}).to(torch::kLong);
    const std::int64_t B = dims[0].item<std::int64_t>() + 1, C = dims[1].item<std::int64_t>() * 3,
                       H = dims[2].item<std::int64_t>() + 2, W = dims[3].item<std::int64_t>() * 5;
    const bool bf16 = trial % 3 == 2;
    BatchNorm fused(C), plain(C);
    torch::NoGradGuard init_guard;
    fused->weight.uniform_(0.2, 2.0);
    fused->bias.uniform_(-1.0, 1.0);
    plain->weight.copy_(fused->weight);
    plain->bias.copy_(fused->bias);
    fused->fuse_relu = true;
    fused->train();
    plain->train();
    const auto x0 = torch::randn({B, C, H, W}) * (1.0 + trial) + 0.3 * trial;
    const auto gy = torch::randn({B, C, H, W});
    auto run = [&](BatchNorm& bn, torch::Tensor& gx) {
      torch::AutoGradMode grad(true);
      auto x = (bf16 ? x0.to(torch::kBFloat16) : x0.clone()).requires_grad_(true);
      auto y = bn->forward_relu(x);
      y.backward(bf16 ? gy.to(torch::kBFloat16) : gy);
      gx = x.grad().to(torch::kFloat);
      return y.to(torch::kFloat);
    };
    torch::Tensor gx_fused, gx_plain;
    const auto y_fused = run(fused, gx_fused), y_plain = run(plain, gx_plain);
    const double rtol = bf16 ? 2e-2 : 1e-4, atol = bf16 ? 3e-2 : 1e-4;
    SCOPED_TRACE("trial " + std::to_string(trial) + (bf16 ? " bf16" : " fp32"));
    EXPECT_TRUE(torch::allclose(y_fused, y_plain, rtol, atol)) << (y_fused - y_plain).abs().max();
    // Where the bf16 rounding of a pre-activation near 0 puts it on the other side of the ReLU
    // the two differ in that element's mask: compare the gradient's size, not each element.
    if (bf16)
      EXPECT_LT(((gx_fused - gx_plain).norm() / gx_plain.norm()).item<double>(), 3e-2);
    else
      EXPECT_TRUE(torch::allclose(gx_fused, gx_plain, 1e-3, 1e-4)) << (gx_fused - gx_plain).abs().max();
    EXPECT_TRUE(torch::allclose(fused->weight.grad(), plain->weight.grad(), bf16 ? 3e-2 : 1e-4, bf16 ? 0.5 : 1e-3));
    EXPECT_TRUE(torch::allclose(fused->bias.grad(), plain->bias.grad(), bf16 ? 3e-2 : 1e-4, bf16 ? 0.5 : 1e-3));
    EXPECT_TRUE(torch::allclose(fused->running_mean, plain->running_mean, 1e-4, bf16 ? 1e-2 : 1e-5));
    EXPECT_TRUE(torch::allclose(fused->running_var, plain->running_var, bf16 ? 1e-2 : 1e-4, bf16 ? 1e-2 : 1e-5));
    EXPECT_EQ(fused->num_batches_tracked.item<std::int64_t>(), 1);
  }
}

TEST(BatchNorm, FusedReluIsInferencesRelu) {  // eval mode: the running statistics, not the batch's
  BatchNorm bn(4);
  bn->fuse_relu = true;
  bn->eval();
  torch::NoGradGuard no_grad;
  bn->running_mean.copy_(torch::tensor({0.5, -0.5, 1.0, 0.0}));
  bn->running_var.copy_(torch::tensor({1.0, 4.0, 0.25, 2.0}));
  const auto x = torch::randn({2, 4, 3, 5});
  const auto expect = torch::relu((x - bn->running_mean.view({1, 4, 1, 1})) /
                                  torch::sqrt(bn->running_var.view({1, 4, 1, 1}) + bn->eps));
  EXPECT_TRUE(torch::allclose(bn->forward_relu(x.clone()), expect, 1e-5, 1e-6));
}

// A whole network's training step with the fused norm, or on oneDNN's blocked layout, equals
// LibTorch's within rounding: the loss's gradient for every parameter and the batch norms'
// statistics (compact and a residual backbone).
TEST(BatchNorm, FusedNormAndBlockedLayoutNetworkGradientsEqualLibTorchs) {
  for (const bool blocked : {false, true})
  for (const auto backbone : {BackboneKind::kCompact, BackboneKind::kResNet14}) {
    SCOPED_TRACE(blocked ? "blocked layout" : "fused norm");
    ModelConfig c;
    c.backbone = backbone;
    auto a = make_network(c), b = make_network(c);
    a->train();
    b->train();
    if (blocked) a->set_blocked_layout(true);
    else a->set_fused_norm(true);
    torch::manual_seed(3);
    const auto depth = torch::rand({4, 1, c.input_height, c.input_width}), obs = torch::rand({4, 9}) - 0.5;
    for (auto* net : {&a, &b}) {
      const auto out = (*net)->forward(depth, obs);
      (out.u.square().sum() + out.score.sin().sum()).backward();
    }
    const auto pa = a->named_parameters(), pb = b->named_parameters();
    for (const auto& p : pa) {
      const auto& ga = p.value().grad();
      const auto& gb = pb[p.key()].grad();
      ASSERT_TRUE(ga.defined() && gb.defined()) << p.key();
      EXPECT_LT(((ga - gb).norm() / (gb.norm() + 1e-12)).item<double>(), 1e-3) << to_string(backbone) << " " << p.key();
    }
    for (const auto& m : a->named_buffers())
      if (m.value().is_floating_point())
        EXPECT_TRUE(torch::allclose(m.value(), b->named_buffers()[m.key()], 1e-4, 1e-5)) << m.key();
  }
}

TEST(Conv, OneDnnInferencePathEqualsConv2d) {
  Conv conv(ConvOptions{16, 32, 3, 2, 1, true});
  const auto x = torch::randn({1, 16, 12, 20});
  const auto reference = torch::conv2d(x, conv->weight, conv->bias, {2, 2}, {1, 1});
  torch::NoGradGuard no_grad;
  EXPECT_TRUE(torch::allclose(conv->forward(x), reference, 1e-4, 1e-5));
}

}  // namespace
}  // namespace saga::model
