#include "saga/model/batch_norm.hpp"

#include "saga/core/error.hpp"

namespace saga::model {

namespace {

const AllReduceSum* g_sum = nullptr;  // the run's all-reduce while a BatchNormSync is alive

using torch::autograd::AutogradContext;
using torch::autograd::tensor_list;

// y = (x - mean) / sqrt(var + eps) * weight + bias with mean and var over every process's batch.
// Statistics in float64 (one pass: the sums of x and x^2), so that the split into processes
// changes them by rounding only.
struct SyncBatchNormFunction : public torch::autograd::Function<SyncBatchNormFunction> {
  static tensor_list forward(AutogradContext* ctx, const torch::Tensor& x, const torch::Tensor& weight,
                             const torch::Tensor& bias, double eps) {
    const std::int64_t C = x.size(1);
    const auto xd = x.to(torch::kFloat64);
    auto stats = torch::cat({xd.sum({0, 2, 3}), (xd * xd).sum({0, 2, 3}),
                             torch::full({1}, static_cast<double>(x.numel() / C), xd.options())});
    (*g_sum)(stats);
    const double n = stats[2 * C].item<double>();
    const auto mean = stats.slice(0, 0, C) / n;
    const auto var = (stats.slice(0, C, 2 * C) / n - mean * mean).clamp_min(0.0);
    const auto invstd = (var + eps).rsqrt();
    const auto xhat = ((xd - mean.view({1, C, 1, 1})) * invstd.view({1, C, 1, 1})).to(x.scalar_type());
    const auto y = xhat * weight.view({1, C, 1, 1}) + bias.view({1, C, 1, 1});
    ctx->save_for_backward({xhat, weight, invstd.to(x.scalar_type())});
    ctx->saved_data["n"] = n;
    return {y, mean.to(x.scalar_type()), (var * (n / std::max(n - 1.0, 1.0))).to(x.scalar_type())};
  }

  static tensor_list backward(AutogradContext* ctx, tensor_list grads) {
    const auto saved = ctx->get_saved_variables();
    const auto &xhat = saved[0], &weight = saved[1], &invstd = saved[2];
    const double n = ctx->saved_data["n"].toDouble();
    const auto gy = grads[0];
    const std::int64_t C = xhat.size(1);
    const auto sum_gy = gy.sum({0, 2, 3}, false, torch::kFloat64);
    const auto sum_gy_xhat = (gy * xhat).sum({0, 2, 3}, false, torch::kFloat64);
    // The parameters' gradients are this process's (the run averages every gradient after the
    // backward pass); the input's needs both sums over every process.
    const auto grad_weight = sum_gy_xhat.to(gy.scalar_type());
    const auto grad_bias = sum_gy.to(gy.scalar_type());
    auto sums = torch::cat({sum_gy, sum_gy_xhat});
    (*g_sum)(sums);
    const auto mean_gy = (sums.slice(0, 0, C) / n).to(gy.scalar_type()).view({1, C, 1, 1});
    const auto mean_gy_xhat = (sums.slice(0, C, 2 * C) / n).to(gy.scalar_type()).view({1, C, 1, 1});
    const auto grad_x = (gy - mean_gy - xhat * mean_gy_xhat) * (weight * invstd).view({1, C, 1, 1});
    return {grad_x, grad_weight, grad_bias, torch::Tensor()};
  }
};

}  // namespace

BatchNormImpl::BatchNormImpl(std::int64_t features, double e, double m) : num_features(features), eps(e), momentum(m) {
  reset();
}

void BatchNormImpl::reset() {  // as torch::nn::BatchNorm2d's: the same names, order and values
  weight = register_parameter("weight", torch::ones({num_features}));
  bias = register_parameter("bias", torch::zeros({num_features}));
  running_mean = register_buffer("running_mean", torch::zeros({num_features}));
  running_var = register_buffer("running_var", torch::ones({num_features}));
  num_batches_tracked = register_buffer("num_batches_tracked", torch::tensor(0, torch::dtype(torch::kLong)));
}

void BatchNormImpl::pretty_print(std::ostream& stream) const {
  stream << "saga::model::BatchNorm(" << num_features << ", eps=" << eps << ", momentum=" << momentum << ")";
}

torch::Tensor BatchNormImpl::forward(const torch::Tensor& input) {
  if (input.dim() != 4 || input.size(1) != num_features)
    throw error("BatchNorm(", num_features, ") expects a [B, ", num_features, ", H, W] input, got ", input.sizes());
  if (is_training()) {
    torch::NoGradGuard no_grad;
    num_batches_tracked += 1;
  }
  if (!is_training() || g_sum == nullptr)  // torch::nn::BatchNorm2d's call
    return torch::batch_norm(input, weight, bias, running_mean, running_var, is_training(), momentum, eps,
                             at::globalContext().userEnabledCuDNN());
  const auto out = SyncBatchNormFunction::apply(input, weight, bias, eps);
  {
    torch::NoGradGuard no_grad;
    running_mean.mul_(1.0 - momentum).add_(out[1], momentum);
    running_var.mul_(1.0 - momentum).add_(out[2], momentum);
  }
  return out[0];
}

BatchNormSync::BatchNormSync(AllReduceSum sum) {
  if (g_sum != nullptr) throw error("a BatchNormSync is already alive in this process");
  g_sum = new AllReduceSum(std::move(sum));
}

BatchNormSync::~BatchNormSync() {
  delete g_sum;
  g_sum = nullptr;
}

}  // namespace saga::model
