// The fused optimiser step against LibTorch's clip_grad_norm_ and AdamW, over seeded steps.
#include <gtest/gtest.h>

#include "saga/core/error.hpp"
#include "saga/train/optimizer.hpp"

namespace saga::train {
namespace {

torch::nn::Sequential small_net() {
  return torch::nn::Sequential(torch::nn::Linear(7, 33), torch::nn::Tanh(), torch::nn::Linear(33, 5));
}

void copy_weights(torch::nn::Sequential& from, torch::nn::Sequential& to) {
  torch::NoGradGuard no_grad;
  const auto a = from->parameters(), b = to->parameters();
  for (size_t i = 0; i < a.size(); ++i) b[i].copy_(a[i]);
}

TEST(FusedAdamW, MatchesClipGradNormAndAdamWStepForStep) {
  for (const double clip : {0.0, 1e9, 0.05}) {  // off, never reached, always reached
    torch::manual_seed(3);
    auto net_ref = small_net(), net = small_net();
    copy_weights(net_ref, net);
    const auto options = torch::optim::AdamWOptions(3e-3).weight_decay(0.05).betas({0.8, 0.95}).eps(1e-6);
    torch::optim::AdamW ref(net_ref->parameters(), options), fused(net->parameters(), options);
    for (int step = 0; step < 25; ++step) {
      const auto x = torch::randn({16, 7}), y = torch::randn({16, 5}) * (1 + step);  // growing gradients
      for (auto* n : {&net_ref, &net}) {
        (*n)->zero_grad();
        torch::mse_loss((*n)->forward(x), y).backward();
      }
      double norm_ref = 0;
      for (const auto& p : net_ref->parameters()) norm_ref += p.grad().square().sum().item<double>();
      norm_ref = std::sqrt(norm_ref);
      if (clip > 0) torch::nn::utils::clip_grad_norm_(net_ref->parameters(), clip);
      ref.step();
      const double norm = fused_adamw_step(fused, clip);
      EXPECT_NEAR(norm, norm_ref, 1e-5 * norm_ref) << "step " << step;
      const auto a = net_ref->parameters(), b = net->parameters();
      for (size_t i = 0; i < a.size(); ++i) {
        const double diff = (a[i] - b[i]).abs().max().item<double>();
        ASSERT_LT(diff, 2e-6) << "clip " << clip << " step " << step << " parameter " << i;
      }
    }
    // The moments live in the AdamW object's state, as LibTorch's: its step counts agree.
    for (const auto& kv : fused.state())
      EXPECT_EQ(static_cast<const torch::optim::AdamWParamState&>(*kv.second).step(), 25);
    EXPECT_EQ(fused.state().size(), ref.state().size());
  }
}

TEST(FusedAdamW, RefusesWhatItDoesNotImplement) {
  auto net = small_net();
  torch::optim::AdamW amsgrad(net->parameters(), torch::optim::AdamWOptions(1e-3).amsgrad(true));
  torch::mse_loss(net->forward(torch::randn({4, 7})), torch::zeros({4, 5})).backward();
  EXPECT_THROW(fused_adamw_step(amsgrad, 0.0), Error);
  auto wide = torch::nn::Linear(3, 2);
  wide->to(torch::kFloat64);
  torch::optim::AdamW opt(wide->parameters(), torch::optim::AdamWOptions(1e-3));
  wide->forward(torch::randn({2, 3}, torch::kFloat64)).sum().backward();
  EXPECT_THROW(fused_adamw_step(opt, 0.0), Error);
}

}  // namespace
}  // namespace saga::train
