#pragma once
// The inference form of a planner network, made once when a model is loaded for planning.
//
// Training keeps the trainable PlannerNet (autograd, batch-norm with its statistics); planning
// runs this snapshot of it:
//   * backbone: batch-norm folded into the convolutions (BackboneImpl::folded), the weights
//     reordered once into oneDNN's blocked layout, and the feature maps kept in that layout from
//     the first convolution to the last (one reorder in, one out), as frozen TorchScript does;
//     without oneDNN, at::conv2d with the folded weights;
//   * head (SAGA, SAGA w/o PPE, YOPO): no LibTorch op at all. The linear layers run a packed
//     register-blocked kernel (src/model/kernels.hpp), layer norm, attention and the output
//     non-linearities are plain loops, every buffer is kept between calls; the PPE term
//     W_pe a_i + b_pe is a per-token constant, added once per token;
//   * under c10::InferenceMode (no autograd bookkeeping, no version counters).
// The outputs equal PlannerNet::forward in eval mode up to float rounding (tests: within 1e-5).
#include <memory>
#include <string>

#include "saga/model/networks.hpp"

namespace saga::model {

// One forward pass's outputs, in the inference form's own buffers: valid until its next call.
struct InferenceOutput {
  const float* u = nullptr;      // [batch][anchors][9], in [-1, 1]
  const float* score = nullptr;  // [batch][anchors], >= 0
  int batch = 0, anchors = 0;
};

class InferenceNet {
 public:
  // Snapshots net's weights (eval statistics); later changes to net are not seen.
  explicit InferenceNet(PlannerNetImpl& net);
  ~InferenceNet();
  InferenceNet(InferenceNet&&) noexcept;
  InferenceNet& operator=(InferenceNet&&) noexcept;

  // depth [B, 1, H, W] float32 on the CPU, normalised to [0, 1]; obs: B x 9 floats
  // (normalize_observation). The hot path of planning: after the first call at a batch size the
  // head allocates nothing.
  InferenceOutput run(const torch::Tensor& depth, const float* obs);
  // The same with tensors in and out (a copy), shapes checked as PlannerNet::forward does.
  NetOutput forward(const torch::Tensor& depth, const torch::Tensor& obs);

  const ModelConfig& config() const;
  // What runs, e.g. "backbone: oneDNN, 5 convs with batch-norm folded; head: avx512 kernels".
  std::string describe() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace saga::model
