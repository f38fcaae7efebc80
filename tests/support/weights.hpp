#pragma once
// The parameters of a model file, copied, for tests that compare the weights of two runs.
#include <string>
#include <vector>

#include "saga/model/model_file.hpp"

namespace saga::testing {

inline std::vector<torch::Tensor> weights_of(const std::string& model) {
  auto m = model::load_model(model);
  std::vector<torch::Tensor> w;
  for (const auto& p : m.net->parameters()) w.push_back(p.detach().clone());
  return w;
}

}  // namespace saga::testing
