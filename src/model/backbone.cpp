#include "saga/model/backbone.hpp"

#include <ATen/Config.h>

#include "saga/core/error.hpp"
#include "saga/model/batch_norm.hpp"
#include "saga/model/conv.hpp"

namespace saga::model {

namespace {

// Tracks the feature map through construction for the MAC count and the shape check.
struct Shape {
  int c, h, w;
  std::int64_t macs = 0;
  void conv(int out, int k, int stride, int pad) {
    h = (h + 2 * pad - k) / stride + 1;
    w = (w + 2 * pad - k) / stride + 1;
    macs += static_cast<std::int64_t>(out) * h * w * c * k * k;
    c = out;
  }
};

FoldedConv fold(const ConvImpl& conv, const BatchNormImpl& bn, bool relu) {
  torch::NoGradGuard no_grad;
  // In double, so that the folded form differs from conv-then-BN by float rounding only.
  const auto var = bn.running_var.to(torch::kFloat64), mean = bn.running_mean.to(torch::kFloat64);
  const auto gamma = bn.weight.defined() ? bn.weight.to(torch::kFloat64) : torch::ones_like(var);
  const auto beta = bn.bias.defined() ? bn.bias.to(torch::kFloat64) : torch::zeros_like(var);
  const auto scale = gamma / torch::sqrt(var + bn.eps);
  FoldedConv f;
  f.weight = (conv.weight.to(torch::kFloat64) * scale.view({-1, 1, 1, 1})).to(torch::kFloat32).contiguous();
  auto shift = beta - mean * scale;
  if (conv.bias.defined()) shift = shift + conv.bias.to(torch::kFloat64) * scale;
  f.bias = shift.to(torch::kFloat32).contiguous();
  f.stride = conv.options().stride;
  f.padding = conv.options().padding;
  f.relu = relu;
  return f;
}

void conv_bn_relu(torch::nn::Sequential& net, Shape& s, int out, int k, int stride) {
  const int pad = k / 2;
  const int in = s.c;
  s.conv(out, k, stride, pad);
  net->push_back(Conv(ConvOptions{in, out, k, stride, pad, /*bias=*/false}));
  net->push_back(BatchNorm(out));
  net->push_back(torch::nn::ReLU(torch::nn::ReLUOptions(/*inplace=*/true)));
}

class BasicBlockImpl : public torch::nn::Module {
 public:
  BasicBlockImpl(Shape& s, int out, int stride) {
    const int in = s.c;
    conv1_ = register_module("conv1", Conv(ConvOptions{in, out, 3, stride, 1, /*bias=*/false}));
    bn1_ = register_module("bn1", BatchNorm(out));
    conv2_ = register_module("conv2", Conv(ConvOptions{out, out, 3, 1, 1, /*bias=*/false}));
    bn2_ = register_module("bn2", BatchNorm(out));
    Shape shortcut{s.c, s.h, s.w};
    s.conv(out, 3, stride, 1);
    s.conv(out, 3, 1, 1);
    if (stride != 1 || in != out) {
      down_ = register_module("down", torch::nn::Sequential(
          Conv(ConvOptions{in, out, 1, stride, 0, /*bias=*/false}), BatchNorm(out)));
      shortcut.conv(out, 1, stride, 0);
      s.macs += static_cast<std::int64_t>(out) * shortcut.h * shortcut.w * in;  // the 1x1 projection
    }
  }
  BackboneStep folded() const {
    BackboneStep step;
    step.kind = BackboneStep::Kind::kBlock;
    step.conv = fold(*conv1_, *bn1_, /*relu=*/true);
    step.conv2 = fold(*conv2_, *bn2_, /*relu=*/false);
    if (down_) step.down = fold(*(*down_)[0]->as<ConvImpl>(), *(*down_)[1]->as<BatchNormImpl>(), false);
    return step;
  }
  void set_fused_norm(bool fused) { bn1_->fuse_relu = fused; }
  torch::Tensor forward(const torch::Tensor& x) {
    auto y = bn1_->forward_relu(conv1_(x));
    y = bn2_(conv2_(y));
    return torch::relu(y + (down_ ? down_->forward(x) : x));
  }

 private:
  Conv conv1_{nullptr}, conv2_{nullptr};
  BatchNorm bn1_{nullptr}, bn2_{nullptr};
  torch::nn::Sequential down_{nullptr};
};
TORCH_MODULE(BasicBlock);

void add_layer(torch::nn::Sequential& net, Shape& s, int out, int stride, int blocks) {
  for (int b = 0; b < blocks; ++b) net->push_back(BasicBlock(s, out, b == 0 ? stride : 1));
}

}  // namespace

BackboneImpl::BackboneImpl(const ModelConfig& config) {
  Shape s{1, config.input_height, config.input_width};
  net_ = torch::nn::Sequential();
  switch (config.backbone) {
    case BackboneKind::kCompact:
      // Five stride-2 stages: 96x160 -> 3x5 with 16-32-64-96-128 channels (~15 M MACs).
      for (int out : {16, 32, 64, 96, 128}) conv_bn_relu(net_, s, out, out == 16 ? 5 : 3, 2);
      break;
    case BackboneKind::kResNet14:
      // 7x7/2 stem, 3x3/2 max-pool, three residual layers of stride 2 (total stride 32).
      conv_bn_relu(net_, s, 64, 7, 2);
      net_->push_back(torch::nn::MaxPool2d(torch::nn::MaxPool2dOptions(3).stride(2).padding(1)));
      s.h = (s.h + 2 - 3) / 2 + 1;
      s.w = (s.w + 2 - 3) / 2 + 1;
      add_layer(net_, s, 64, 2, 2);
      add_layer(net_, s, 128, 2, 2);
      add_layer(net_, s, 256, 2, 2);
      break;
    case BackboneKind::kResNet18:
      // YOPO's variant: 7x7/2 stem on one channel, no max-pool, layer1 of stride 2, no avg-pool.
      conv_bn_relu(net_, s, 64, 7, 2);
      add_layer(net_, s, 64, 2, 2);
      add_layer(net_, s, 128, 2, 2);
      add_layer(net_, s, 256, 2, 2);
      add_layer(net_, s, 512, 2, 2);
      break;
  }
  if (s.h != config.lattice.rows || s.w != config.lattice.cols)
    throw error("backbone ", to_string(config.backbone), " maps a ", config.input_width, "x", config.input_height,
                " input to a ", s.w, "x", s.h, " grid, but the lattice is ", config.lattice.cols, "x",
                config.lattice.rows, " (use a ", 32 * config.lattice.cols, "x", 32 * config.lattice.rows,
                " input for this backbone)");
  register_module("net", net_);
  out_channels_ = s.c;
  macs_ = s.macs;
}

std::vector<BackboneStep> BackboneImpl::folded() const {
  std::vector<BackboneStep> steps;
  const auto& layers = net_->children();
  for (size_t i = 0; i < layers.size(); ++i) {
    if (const auto* conv = layers[i]->as<ConvImpl>()) {
      // conv_bn_relu: Conv, BatchNorm, ReLU
      BackboneStep step;
      step.conv = fold(*conv, *layers.at(i + 1)->as<BatchNormImpl>(), /*relu=*/true);
      steps.push_back(step);
      i += 2;
    } else if (const auto* pool = layers[i]->as<torch::nn::MaxPool2dImpl>()) {
      BackboneStep step;
      step.kind = BackboneStep::Kind::kMaxPool;
      step.pool_kernel = static_cast<int>(pool->options.kernel_size()->at(0));
      step.pool_stride = static_cast<int>(pool->options.stride()->at(0));
      step.pool_padding = static_cast<int>(pool->options.padding()->at(0));
      steps.push_back(step);
    } else if (const auto* block = layers[i]->as<BasicBlockImpl>()) {
      steps.push_back(block->folded());
    } else {
      throw error("backbone layer ", i, " (", layers[i]->name(), ") has no inference form");
    }
  }
  return steps;
}

void BackboneImpl::set_fused_norm(bool fused) {
  for (const auto& layer : net_->children()) {
    if (auto* bn = layer->as<BatchNormImpl>()) bn->fuse_relu = fused;
    if (auto* block = layer->as<BasicBlockImpl>()) block->set_fused_norm(fused);
  }
}

torch::Tensor BackboneImpl::forward(const torch::Tensor& depth) {
  // The sequence's own forward, except that a batch norm followed by a ReLU runs as one
  // (BatchNormImpl::forward_relu: fused in training where set_fused_norm asked for it).
#if AT_MKLDNN_ENABLED()
  const bool blocked = blocked_ && is_training() && depth.device().is_cpu() && depth.scalar_type() == torch::kFloat;
#else
  const bool blocked = false;
#endif
  torch::Tensor x = blocked ? depth.contiguous().to_mkldnn() : depth;
  const auto& layers = net_->children();
  for (size_t i = 0; i < layers.size(); ++i) {
    if (auto* bn = layers[i]->as<BatchNormImpl>(); bn && i + 1 < layers.size() && layers[i + 1]->as<torch::nn::ReLUImpl>()) {
      x = bn->forward_relu(x);
      ++i;
    } else {
      x = (net_->begin() + static_cast<std::ptrdiff_t>(i))->forward(x);
    }
  }
  return blocked ? x.to_dense() : x;
}

}  // namespace saga::model
