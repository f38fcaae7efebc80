#include "saga/model/networks.hpp"

#include <cmath>

#include "saga/core/anchor_lattice.hpp"
#include "saga/core/error.hpp"

namespace saga::model {

SelfAttentionImpl::SelfAttentionImpl(int dim, int heads) : heads_(heads) {
  qkv_ = register_module("qkv", torch::nn::Linear(dim, 3 * dim));
  out_ = register_module("out", torch::nn::Linear(dim, dim));
}

torch::Tensor SelfAttentionImpl::forward(const torch::Tensor& x) {
  const auto B = x.size(0), N = x.size(1), C = x.size(2);
  const auto d = C / heads_;
  // [B, N, 3, h, d] -> [3, B, h, N, d]
  const auto qkv = qkv_(x).view({B, N, 3, heads_, d}).permute({2, 0, 3, 1, 4});
  const auto q = qkv[0], k = qkv[1], v = qkv[2];
  const auto attn = torch::softmax(torch::matmul(q, k.transpose(-2, -1)) / std::sqrt(static_cast<double>(d)), -1);
  const auto y = torch::matmul(attn, v).transpose(1, 2).reshape({B, N, C});
  return out_(y);
}

namespace {
torch::Tensor anchor_angle_table(const LatticeConfig& lattice) {
  const AnchorLattice l(lattice);
  auto t = torch::empty({l.size(), 2}, torch::kFloat32);
  for (int i = 0; i < l.size(); ++i) {
    t[i][0] = static_cast<float>(l.anchor(i).yaw_rad);
    t[i][1] = static_cast<float>(l.anchor(i).pitch_rad);
  }
  return t;
}

torch::Tensor rotation_table(const LatticeConfig& lattice) {
  const AnchorLattice l(lattice);
  auto t = torch::empty({l.size(), 3, 3}, torch::kFloat32);
  for (int i = 0; i < l.size(); ++i)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) t[i][r][c] = static_cast<float>(l.anchor(i).R_bp(r, c));
  return t;
}
}  // namespace

SagaHeadImpl::SagaHeadImpl(const ModelConfig& config, int in_channels) : config_(config), in_channels_(in_channels) {
  const int C = config.hidden_dim;
  proj_ = register_module("proj", torch::nn::Linear(in_channels, C));
  if (config.use_ppe()) ppe_ = register_module("ppe", torch::nn::Linear(2, C));
  norm1_ = register_module("norm1", torch::nn::LayerNorm(torch::nn::LayerNormOptions({C})));
  attention_ = register_module("attention", SelfAttention(C, config.heads));
  modulation_ = register_module("modulation",
                                torch::nn::Sequential(torch::nn::Linear(9, config.modulation_hidden), torch::nn::ReLU(),
                                                      torch::nn::Linear(config.modulation_hidden, 2 * C)));
  norm2_ = register_module("norm2", torch::nn::LayerNorm(torch::nn::LayerNormOptions({C})));
  head_ = register_module("head", torch::nn::Linear(C, 10));
  anchor_angles_ = register_buffer("anchor_angles", anchor_angle_table(config.lattice));
}

torch::Tensor SagaHeadImpl::forward(const torch::Tensor& features, const torch::Tensor& obs) {
  // [B, C, rows, cols] -> [B, N, C]: row-major tokens, one per anchor cell.
  const auto tokens = features.flatten(2).transpose(1, 2);
  // Contiguous, the projection folds the batch into one GEMM; transposed, LibTorch's matmul takes
  // a batched GEMM against the weight expanded per sample, 1 ms slower forward and backward at
  // batch 16 and what the first trained models did (set_legacy_tokens).
  return forward_tokens(proj_(legacy_tokens_ ? tokens : tokens.contiguous()), obs);
}

torch::Tensor SagaHeadImpl::forward_tokens(const torch::Tensor& tokens, const torch::Tensor& obs) {
  auto z = tokens;
  if (ppe_) z = z + ppe_(anchor_angles_).unsqueeze(0);  // z~_i = z_i + W_pe a_i + b_pe
  z = z + attention_(norm1_(z));                          // Z1 = Z~ + MHA(LN(Z~))
  const auto gb = modulation_->forward(obs).unsqueeze(1); // [B, 1, 2 C]
  const auto gamma = gb.narrow(2, 0, config_.hidden_dim), beta = gb.narrow(2, config_.hidden_dim, config_.hidden_dim);
  z = norm2_(z) * (1 + torch::tanh(gamma)) + beta;        // Z2 = LN(Z1) (1 + tanh g) + b
  return head_(z);                                         // [B, N, 10]
}

std::int64_t SagaHeadImpl::macs() const {
  const std::int64_t N = config_.lattice.rows * config_.lattice.cols, C = config_.hidden_dim;
  std::int64_t m = N * in_channels_ * C;        // projection
  m += N * C * 3 * C + 2 * N * N * C + N * C * C;  // qkv, scores and weighted sum, output
  m += 9 * config_.modulation_hidden + config_.modulation_hidden * 2 * C;
  m += N * C * 10;
  if (ppe_) m += N * 2 * C;
  return m;
}

YopoHeadImpl::YopoHeadImpl(const ModelConfig& config, int in_channels) : config_(config), in_channels_(in_channels) {
  const int F = config.yopo_feature_dim, H = config.yopo_hidden;
  proj_ = register_module("proj", torch::nn::Conv2d(torch::nn::Conv2dOptions(in_channels, F, 1)));
  mlp_ = register_module("mlp", torch::nn::Sequential(torch::nn::Conv2d(torch::nn::Conv2dOptions(F + 9, H, 1)),
                                                      torch::nn::ReLU(),
                                                      torch::nn::Conv2d(torch::nn::Conv2dOptions(H, H, 1)),
                                                      torch::nn::ReLU(),
                                                      torch::nn::Conv2d(torch::nn::Conv2dOptions(H, 10, 1))));
  R_bp_ = register_buffer("R_bp", rotation_table(config.lattice));
}

torch::Tensor YopoHeadImpl::forward(const torch::Tensor& features, const torch::Tensor& obs) {
  const auto B = features.size(0);
  const int rows = config_.lattice.rows, cols = config_.lattice.cols;
  // obs as three body-frame vectors [B, 3, 3]; each rotated into every primitive frame:
  // x_p = R_bp^T x_b -> [B, N, 3, 3] -> [B, 9, rows, cols].
  const auto o3 = obs.view({B, 3, 3});
  const auto rotated = torch::einsum("nji,bkj->bnki", {R_bp_, o3}).reshape({B, rows * cols, 9});
  const auto tiled = rotated.transpose(1, 2).reshape({B, 9, rows, cols});
  const auto x = torch::cat({proj_(features), tiled}, 1);
  return mlp_->forward(x).flatten(2).transpose(1, 2);  // [B, N, 10]
}

std::int64_t YopoHeadImpl::macs() const {
  const std::int64_t N = config_.lattice.rows * config_.lattice.cols, F = config_.yopo_feature_dim,
                     H = config_.yopo_hidden;
  return N * (in_channels_ * F + (F + 9) * H + H * H + H * 10);
}

PlannerNetImpl::PlannerNetImpl(const ModelConfig& config) : config_(config) {
  config_.validate();
  backbone_ = register_module("backbone", Backbone(config_));
  if (config_.use_attention()) {
    saga_ = register_module("saga_head", SagaHead(config_, backbone_->out_channels()));
  } else {
    yopo_ = register_module("yopo_head", YopoHead(config_, backbone_->out_channels()));
  }
}

NetOutput PlannerNetImpl::split(const torch::Tensor& raw) const {
  return {torch::tanh(raw.narrow(2, 0, 9)), torch::softplus(raw.select(2, 9))};
}

NetOutput PlannerNetImpl::forward(const torch::Tensor& depth, const torch::Tensor& obs) {
  if (depth.dim() != 4 || depth.size(1) != 1 || depth.size(2) != config_.input_height ||
      depth.size(3) != config_.input_width)
    throw error("network input must be [B, 1, ", config_.input_height, ", ", config_.input_width, "], got ",
                depth.sizes());
  if (obs.dim() != 2 || obs.size(0) != depth.size(0) || obs.size(1) != 9)
    throw error("network observation must be [B, 9] with B = ", depth.size(0), ", got ", obs.sizes());
  return forward_features(backbone_(depth), obs);
}

NetOutput PlannerNetImpl::forward_features(const torch::Tensor& features, const torch::Tensor& obs) {
  return split(saga_ ? saga_->forward(features, obs) : yopo_->forward(features, obs));
}

NetOutput PlannerNetImpl::forward_tokens(const torch::Tensor& tokens, const torch::Tensor& obs) {
  if (!saga_) throw error("forward_tokens needs an attention model (saga or saga-noppe)");
  return split(saga_->forward_tokens(tokens, obs));
}

std::int64_t PlannerNetImpl::macs() const {
  return backbone_->macs() + (saga_ ? saga_->macs() : yopo_->macs());
}

std::int64_t PlannerNetImpl::parameter_count() const {
  std::int64_t n = 0;
  for (const auto& p : parameters()) n += p.numel();
  return n;
}

PlannerNet make_network(const ModelConfig& config) {
  torch::manual_seed(config.seed);
  return PlannerNet(config);
}

}  // namespace saga::model
