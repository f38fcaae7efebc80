#include "saga/model/conv.hpp"

#include <ATen/Config.h>

#include <cmath>

namespace saga::model {

ConvImpl::ConvImpl(const ConvOptions& o) : options_(o) {
  weight = register_parameter("weight", torch::empty({o.out, o.in, o.kernel, o.kernel}));
  if (o.bias) bias = register_parameter("bias", torch::empty({o.out}));
  reset_parameters();
}

void ConvImpl::reset_parameters() {
  torch::NoGradGuard no_grad;
  torch::nn::init::kaiming_uniform_(weight, std::sqrt(5.0));
  if (bias.defined()) {
    const double bound = 1.0 / std::sqrt(static_cast<double>(options_.in * options_.kernel * options_.kernel));
    torch::nn::init::uniform_(bias, -bound, bound);
  }
}

torch::Tensor ConvImpl::forward(const torch::Tensor& x) {
  const int s = options_.stride, p = options_.padding;
#if AT_MKLDNN_ENABLED()
  if (x.device().is_cpu() && x.scalar_type() == torch::kFloat32 && !torch::GradMode::is_enabled() &&
      x.size(0) == 1) {
    return at::mkldnn_convolution(x.contiguous(), weight, bias.defined() ? c10::optional<at::Tensor>(bias) : c10::nullopt,
                                  {p, p}, {s, s}, {1, 1}, /*groups=*/1);
  }
#endif
  return torch::conv2d(x, weight, bias, {s, s}, {p, p});
}

}  // namespace saga::model
