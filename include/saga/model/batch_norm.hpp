#pragma once
// The backbones' batch normalisation: LibTorch's BatchNorm2d (the same parameters and buffers by
// name, order and initial value, the same torch::batch_norm call: model files and training runs
// are those of torch::nn::BatchNorm2d bit for bit), whose batch statistics can also be taken over
// the batches of every process of a data-parallel run (synchronised batch-norm, as PyTorch's
// SyncBatchNorm). LibTorch's own class cannot be derived from (its base's members are not
// exported from libtorch). Without a sync set it is BatchNorm2d exactly; with one, a training
// forward pass sums each channel's count, sum and sum of squares over all processes, and the
// backward pass sums the two reductions of its gradient (the gradient's and the gradient times
// the normalised input), so that N processes with batch B/N normalise as one with batch B.
#include <torch/torch.h>

#include <cstdint>
#include <functional>
#include <ostream>

namespace saga::model {

// Sums a float64 tensor elementwise over every process of the run, in place (an all-reduce); the
// same call on every process, in the same order.
using AllReduceSum = std::function<void(torch::Tensor&)>;

class BatchNormImpl : public torch::nn::Cloneable<BatchNormImpl> {
 public:
  explicit BatchNormImpl(std::int64_t num_features, double eps = 1e-5, double momentum = 0.1);
  void reset() override;
  void pretty_print(std::ostream& stream) const override;
  torch::Tensor forward(const torch::Tensor& input);  // [B, C, H, W]
  // relu(forward(input)). In training with `fuse_relu` set (and no BatchNormSync alive) in one
  // function of its own, forward and backward: each channel's statistics, normalisation and ReLU
  // in one sweep that stays in the cache, the backward's mask, both reductions and the input's
  // gradient likewise, float32 arithmetic for float32 and bfloat16 inputs. The same values as
  // LibTorch's batch_norm + relu up to float rounding (and the same running statistics);
  // otherwise exactly relu(forward(input)).
  torch::Tensor forward_relu(const torch::Tensor& input);

  bool fuse_relu = false;  // the trainer's train.fused_norm

  std::int64_t num_features;
  double eps, momentum;
  torch::Tensor weight, bias, running_mean, running_var, num_batches_tracked;
};
TORCH_MODULE(BatchNorm);

// While alive, every BatchNorm in training mode of this process takes its statistics through
// `sum` (one data-parallel run a process; not nested).
class BatchNormSync {
 public:
  explicit BatchNormSync(AllReduceSum sum);
  ~BatchNormSync();
  BatchNormSync(const BatchNormSync&) = delete;
  BatchNormSync& operator=(const BatchNormSync&) = delete;
};

}  // namespace saga::model
