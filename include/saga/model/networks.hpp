#pragma once
// The planner networks: SAGA (paper, "The Proposed SAGA"), SAGA w/o PPE (the same with the polar
// positional encoding off) and YOPO (Lu et al., RA-L 2024), each a backbone plus a head that
// maps C x rows x cols features and the 9-value observation to 9 tanh outputs and one softplus
// score per anchor.
#include <torch/torch.h>

#include "saga/model/backbone.hpp"
#include "saga/model/model_config.hpp"

namespace saga::model {

struct NetOutput {
  torch::Tensor u;      // [B, N, 9] in [-1, 1]: d_yaw, d_pitch, r, v_p (3), a_p (3)
  torch::Tensor score;  // [B, N] >= 0, lower is better
};

// Multi-head self-attention over a token set (batch first): [B, N, C] -> [B, N, C].
class SelfAttentionImpl : public torch::nn::Module {
 public:
  SelfAttentionImpl(int dim, int heads);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  int heads_;
  torch::nn::Linear qkv_{nullptr}, out_{nullptr};
};
TORCH_MODULE(SelfAttention);

// Tokens -> PPE -> pre-norm self-attention with residual -> goal-aware modulation -> head.
class SagaHeadImpl : public torch::nn::Module {
 public:
  SagaHeadImpl(const ModelConfig& config, int in_channels);
  // features [B, C, rows, cols], obs [B, 9]
  torch::Tensor forward(const torch::Tensor& features, const torch::Tensor& obs);
  // From projected tokens [B, N, C_h] (row-major anchor order): the part after tokenisation.
  torch::Tensor forward_tokens(const torch::Tensor& tokens, const torch::Tensor& obs);
  std::int64_t macs() const;
  // The tokens handed to the projection as the view they are (true; the float roundings of
  // the first trained models) or made contiguous first (false, the default: faster).
  void set_legacy_tokens(bool legacy) { legacy_tokens_ = legacy; }

 private:
  ModelConfig config_;
  bool legacy_tokens_ = false;
  torch::nn::Linear proj_{nullptr};   // the 1x1 projection phi, applied per token
  torch::nn::Linear ppe_{nullptr};    // W_pe [yaw, pitch] + b_pe
  torch::nn::LayerNorm norm1_{nullptr}, norm2_{nullptr};
  SelfAttention attention_{nullptr};
  torch::nn::Sequential modulation_{nullptr};  // o -> [gamma, beta]
  torch::nn::Linear head_{nullptr};            // psi: C_h -> 10 per token
  torch::Tensor anchor_angles_;                // [N, 2] (yaw, pitch) in rad
  int in_channels_;
};
TORCH_MODULE(SagaHead);

// YOPO: the observation rotated into each anchor's primitive frame, tiled and concatenated to
// the projected features, then a 1x1 conv MLP. Every anchor is scored on its own.
class YopoHeadImpl : public torch::nn::Module {
 public:
  YopoHeadImpl(const ModelConfig& config, int in_channels);
  torch::Tensor forward(const torch::Tensor& features, const torch::Tensor& obs);
  std::int64_t macs() const;

 private:
  ModelConfig config_;
  torch::nn::Conv2d proj_{nullptr};
  torch::nn::Sequential mlp_{nullptr};
  torch::Tensor R_bp_;  // [N, 3, 3]
  int in_channels_;
};
TORCH_MODULE(YopoHead);

class PlannerNetImpl : public torch::nn::Module {
 public:
  explicit PlannerNetImpl(const ModelConfig& config);
  // depth [B, 1, H, W] normalised to [0, 1]; obs [B, 9] from normalize_observation.
  NetOutput forward(const torch::Tensor& depth, const torch::Tensor& obs);
  // From backbone features [B, C, rows, cols] (tests, feature-level experiments).
  NetOutput forward_features(const torch::Tensor& features, const torch::Tensor& obs);
  // SAGA only: from projected tokens [B, N, C_h].
  NetOutput forward_tokens(const torch::Tensor& tokens, const torch::Tensor& obs);

  const ModelConfig& config() const { return config_; }
  Backbone& backbone() { return backbone_; }
  const Backbone& backbone() const { return backbone_; }
  std::int64_t macs() const;  // multiply-accumulates of one forward at batch 1
  std::int64_t parameter_count() const;
  // SagaHeadImpl::set_legacy_tokens for the SAGA heads (the trainer's train.fused = false).
  void set_legacy_tokens(bool legacy) {
    if (saga_) saga_->set_legacy_tokens(legacy);
  }
  void set_fused_norm(bool fused) { backbone_->set_fused_norm(fused); }  // BackboneImpl::set_fused_norm
  void set_blocked_layout(bool blocked) { backbone_->set_blocked_layout(blocked); }  // BackboneImpl::set_blocked_layout

 private:
  NetOutput split(const torch::Tensor& raw) const;  // [B, N, 10] -> tanh / softplus
  ModelConfig config_;
  Backbone backbone_{nullptr};
  SagaHead saga_{nullptr};
  YopoHead yopo_{nullptr};
};
TORCH_MODULE(PlannerNet);

// Builds the network with its initial weights drawn from config.seed.
PlannerNet make_network(const ModelConfig& config);

}  // namespace saga::model
