#pragma once
// 2-D convolution that always takes oneDNN's kernels for CPU float inference.
//
// Why: LibTorch's heuristic (ConvParams::use_mkldnn, 1.13) sends a batch of one with a 3x3 kernel
// and a small input (N*C*H*W <= 20480) to its native im2col path. With the reference BLAS that
// ran at ~5.6 GFLOP/s; with OpenBLAS, which install_deps.sh installs,
// the late 64 -> 96 layer takes 119 us natively against 74 us in oneDNN (BM_LateConvBatch1).
// Planning no longer comes here: it runs the inference form (inference.hpp), whose
// oneDNN weights are reordered once instead of on every call as below. Training batches (> 1)
// and other devices keep at::conv2d, whose choice is right for them.
#include <torch/torch.h>

namespace saga::model {

struct ConvOptions {
  int in = 1, out = 1, kernel = 3, stride = 1, padding = 0;
  bool bias = true;
};

class ConvImpl : public torch::nn::Module {
 public:
  explicit ConvImpl(const ConvOptions& options);
  torch::Tensor forward(const torch::Tensor& x);
  void reset_parameters();  // Kaiming-uniform as torch::nn::Conv2d
  const ConvOptions& options() const { return options_; }

  torch::Tensor weight, bias;

 private:
  ConvOptions options_;
};
TORCH_MODULE(Conv);

}  // namespace saga::model
