#pragma once
// Convolutional backbones mapping a 1 x H x W depth image to C x rows x cols anchor-aligned
// features (one cell per anchor): YOPO's modified ResNet-18, a ResNet-14, and a compact
// default sized for a CPU. Construction checks that the output grid equals the lattice.
#include <torch/torch.h>

#include <vector>

#include "saga/model/model_config.hpp"

namespace saga::model {

// A convolution with the batch-norm after it folded in, for inference (saga/model/inference.hpp):
// w' = w g / sqrt(var + eps) per output channel, b' = beta - mean g / sqrt(var + eps).
struct FoldedConv {
  torch::Tensor weight, bias;  // [out, in, k, k], [out]; float32, contiguous, no autograd
  int stride = 1, padding = 0;
  bool relu = false;  // a ReLU follows (not for the second conv of a residual block)
};

// One step of a backbone in inference form, in order.
struct BackboneStep {
  enum class Kind { kConv, kMaxPool, kBlock } kind = Kind::kConv;
  FoldedConv conv;           // kConv; kBlock: conv1 (with ReLU)
  FoldedConv conv2;          // kBlock: conv2, then + shortcut, then ReLU
  FoldedConv down;           // kBlock with a projection shortcut (down.weight defined)
  int pool_kernel = 3, pool_stride = 2, pool_padding = 1;  // kMaxPool
};

class BackboneImpl : public torch::nn::Module {
 public:
  explicit BackboneImpl(const ModelConfig& config);
  torch::Tensor forward(const torch::Tensor& depth);  // [B, 1, H, W] -> [B, C, rows, cols]
  int out_channels() const { return out_channels_; }
  // Multiply-accumulates of one forward pass at batch 1.
  std::int64_t macs() const { return macs_; }
  // The layers with batch-norm folded into the convolutions (eval statistics), for inference.
  std::vector<BackboneStep> folded() const;
  // Batch norm and the ReLU after it as one function in training (BatchNormImpl::forward_relu):
  // the trainer's train.fused_norm. Off by default; inference never uses it.
  void set_fused_norm(bool fused);
  // In training, the whole backbone on oneDNN's blocked (opaque) layout, forward and backward:
  // the input reordered once, every convolution, batch norm, ReLU and sum on blocked tensors,
  // the features reordered back at the end (float32 only; the trainer's train.blocked_layout).
  void set_blocked_layout(bool blocked) { blocked_ = blocked; }

 private:
  torch::nn::Sequential net_{nullptr};
  int out_channels_ = 0;
  bool blocked_ = false;
  std::int64_t macs_ = 0;
};
TORCH_MODULE(Backbone);

}  // namespace saga::model
