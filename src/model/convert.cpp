#include "saga/model/convert.hpp"

#include <cmath>

#include "saga/core/error.hpp"

namespace saga::model {

void depth_into_tensor(const float* depth, int width, int height, double max_depth_m, float* out) {
  normalize_depth(depth, width, height, max_depth_m, out);
}

torch::Tensor depth_to_tensor(const float* depth, int width, int height, double max_depth_m) {
  auto t = torch::empty({1, 1, height, width}, torch::kFloat32);
  depth_into_tensor(depth, width, height, max_depth_m, t.data_ptr<float>());
  return t;
}

}  // namespace saga::model
