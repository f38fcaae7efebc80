#include "saga/model/convert.hpp"

#include <cmath>

#include "saga/core/error.hpp"

namespace saga::model {

void depth_into_tensor(const float* depth, int width, int height, double max_depth_m, float* out) {
  const float inv = static_cast<float>(1.0 / max_depth_m);
  const size_t n = static_cast<size_t>(width) * height;
  for (size_t k = 0; k < n; ++k) {
    const float d = depth[k];
    if (std::isnan(d) || d >= max_depth_m) {
      out[k] = 1.0f;  // no return: as far as the sensor sees (YOPO: NaN -> 1)
    } else if (d < 0.0f) {
      throw error("depth pixel ", k % width, ",", k / width, " is negative (", d, " m)");
    } else {
      out[k] = d * inv;
    }
  }
}

torch::Tensor depth_to_tensor(const float* depth, int width, int height, double max_depth_m) {
  auto t = torch::empty({1, 1, height, width}, torch::kFloat32);
  depth_into_tensor(depth, width, height, max_depth_m, t.data_ptr<float>());
  return t;
}

}  // namespace saga::model
