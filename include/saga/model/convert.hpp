#pragma once
// The one place where Eigen/core types and tensors meet.
#include <torch/torch.h>

#include "saga/core/decode.hpp"
#include "saga/core/quintic.hpp"

namespace saga::model {

// Depth in metres (row-major, +inf or NaN for no return) -> [1, 1, H, W] in [0, 1]:
// d / max_depth, clamped, no return -> 1. Throws saga::Error on a negative depth.
torch::Tensor depth_to_tensor(const float* depth, int width, int height, double max_depth_m);
void depth_into_tensor(const float* depth, int width, int height, double max_depth_m, float* out);

}  // namespace saga::model
