#pragma once
// Convolutional backbones mapping a 1 x H x W depth image to C x rows x cols anchor-aligned
// features (one cell per anchor): YOPO's modified ResNet-18, a ResNet-14, and a compact
// default sized for a CPU. Construction checks that the output grid equals the lattice.
#include <torch/torch.h>

#include "saga/model/model_config.hpp"

namespace saga::model {

class BackboneImpl : public torch::nn::Module {
 public:
  explicit BackboneImpl(const ModelConfig& config);
  torch::Tensor forward(const torch::Tensor& depth);  // [B, 1, H, W] -> [B, C, rows, cols]
  int out_channels() const { return out_channels_; }
  // Multiply-accumulates of one forward pass at batch 1.
  std::int64_t macs() const { return macs_; }

 private:
  torch::nn::Sequential net_{nullptr};
  int out_channels_ = 0;
  std::int64_t macs_ = 0;
};
TORCH_MODULE(Backbone);

}  // namespace saga::model
