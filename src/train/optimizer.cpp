#include "saga/train/optimizer.hpp"

#include <cmath>
#include <memory>
#include <sstream>
#include <string>
#include <type_traits>

#include "saga/core/error.hpp"
#include "saga/core/target_clones.hpp"

namespace saga::train {

namespace {

// The key of a parameter in an optimiser's state: its TensorImpl's address, as text (LibTorch
// 1.x) or as the pointer (where the map is keyed so).
template <class Key>
Key state_key(const torch::Tensor& p) {
  if constexpr (std::is_same_v<Key, std::string>) {
    std::ostringstream os;
    os << p.unsafeGetTensorImpl();  // as c10::guts::to_string
    return os.str();
  } else {
    return reinterpret_cast<Key>(p.unsafeGetTensorImpl());
  }
}

SAGA_CLONES double squared_sum(const float* g, std::int64_t n) {
  // In double over float lanes of 8: the sum of ~1M squares keeps its digits.
  double total = 0.0;
  std::int64_t i = 0;
  for (; i + 8 <= n; i += 8) {
    float lane = 0.0f;
    for (int k = 0; k < 8; ++k) lane += g[i + k] * g[i + k];
    total += lane;
  }
  for (; i < n; ++i) total += static_cast<double>(g[i]) * g[i];
  return total;
}

// p = p (1 - lr wd); m = b1 m + (1 - b1) g; v = b2 v + (1 - b2) g^2;
// p -= (lr / bc1) m / (sqrt(v) / sqrt(bc2) + eps), with g scaled by `scale` first.
SAGA_CLONES void adamw_update(float* __restrict p, float* __restrict g, float* __restrict m, float* __restrict v,
                              std::int64_t n, float scale, float decay, float b1, float b2, float step_size,
                              float inv_sqrt_bc2, float eps) {
  const float c1 = 1.0f - b1, c2 = 1.0f - b2;
  for (std::int64_t i = 0; i < n; ++i) {
    const float gi = g[i] * scale;
    g[i] = gi;
    const float mi = m[i] * b1 + gi * c1;
    const float vi = v[i] * b2 + gi * gi * c2;
    m[i] = mi;
    v[i] = vi;
    p[i] = p[i] * decay - step_size * mi / (__builtin_sqrtf(vi) * inv_sqrt_bc2 + eps);
  }
}

}  // namespace

double fused_adamw_step(torch::optim::AdamW& opt, double clip_norm) {
  torch::NoGradGuard no_grad;
  double sq = 0.0;
  for (auto& group : opt.param_groups())
    for (auto& p : group.params()) {
      if (!p.grad().defined()) continue;
      const auto& g = p.grad();
      if (g.scalar_type() != torch::kFloat32 || !g.is_contiguous() || !p.is_contiguous() || g.is_sparse())
        throw error("fused_adamw_step takes dense contiguous float32 parameters and gradients, got ", g.scalar_type());
      sq += squared_sum(g.data_ptr<float>(), g.numel());
    }
  const double norm = std::sqrt(sq);
  // clip_grad_norm_'s coefficient: max_norm / (norm + 1e-6), applied only when below 1.
  const double coef = clip_norm > 0.0 ? clip_norm / (norm + 1e-6) : 1.0;
  const float scale = coef < 1.0 ? static_cast<float>(coef) : 1.0f;
  auto& state = opt.state();
  using Key = typename std::decay_t<decltype(state)>::key_type;
  for (auto& group : opt.param_groups()) {
    auto& o = static_cast<torch::optim::AdamWOptions&>(group.options());
    if (o.amsgrad()) throw error("fused_adamw_step does not implement amsgrad");
    const double b1 = std::get<0>(o.betas()), b2 = std::get<1>(o.betas());
    for (auto& p : group.params()) {
      if (!p.grad().defined()) continue;
      const Key key = state_key<Key>(p);
      auto it = state.find(key);
      if (it == state.end()) {
        auto s = std::make_unique<torch::optim::AdamWParamState>();
        s->step(0);
        s->exp_avg(torch::zeros_like(p, torch::MemoryFormat::Preserve));
        s->exp_avg_sq(torch::zeros_like(p, torch::MemoryFormat::Preserve));
        it = state.emplace(key, std::move(s)).first;
      }
      auto& s = static_cast<torch::optim::AdamWParamState&>(*it->second);
      s.step(s.step() + 1);
      const double bc1 = 1.0 - std::pow(b1, static_cast<double>(s.step()));
      const double bc2 = 1.0 - std::pow(b2, static_cast<double>(s.step()));
      adamw_update(p.data_ptr<float>(), p.grad().data_ptr<float>(), s.exp_avg().data_ptr<float>(),
                   s.exp_avg_sq().data_ptr<float>(), p.numel(), scale, static_cast<float>(1.0 - o.lr() * o.weight_decay()),
                   static_cast<float>(b1), static_cast<float>(b2), static_cast<float>(o.lr() / bc1),
                   static_cast<float>(1.0 / std::sqrt(bc2)), static_cast<float>(o.eps()));
    }
  }
  return norm;
}

}  // namespace saga::train
