#include "saga/model/batch_norm.hpp"

#include <ATen/Parallel.h>

#include <algorithm>

#if defined(__x86_64__)
#include <immintrin.h>
#endif
#include <cmath>

#include "saga/core/error.hpp"
#include "kernels.hpp"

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

// relu(batch_norm(x)) in training, one channel at a time: a channel of the batch (B planes of
// H x W, 245 kB for the compact backbone's first layer at batch 16) stays in a core's L2 cache
// between its passes, where LibTorch's batch_norm and relu each sweep the whole tensor through
// memory. x is [B, C, H, W] contiguous, float32 or bfloat16; weight and bias float32 [C].
// Statistics in double over planes summed in float32 lanes; the mean first, then the squared
// deviations (two passes, as LibTorch's CPU batch norm), the variance biased for the
// normalisation. The loops run in 16 independent lanes, branch-free, so that the compiler
// vectorises them for the instruction set of the clone chosen at run time.
//
// The ReLU's mask is a comparison of x itself with the channel's threshold (x scale + shift > 0
// as sign x > sign t, t = -shift / scale), made the same way in the forward and the backward pass:
// the backward reads x and the output's gradient only (two arrays, not the three of a backward
// from the output), and no rounding of scale x + shift near 0 can put an element on different
// sides of the mask in the two passes.
constexpr int kLanes = 16;

inline float as_float(float v) { return v; }
inline float as_float(c10::BFloat16 v) { return static_cast<float>(v); }

// y > 0 exactly where sign * x > limit.
struct ReluMask {
  float sign, limit;
  ReluMask(float scale, float shift) {
    if (scale > 0.f) sign = 1.f, limit = -shift / scale;
    else if (scale < 0.f) sign = -1.f, limit = shift / scale;
    else sign = 0.f, limit = shift > 0.f ? -1.f : 1.f;  // 0 > -1: all pass; 0 > 1: none
  }
  bool pass(float x) const { return sign * x > limit; }
};

// Two sums over i < n of what f(i, s1, s2) adds to them, in kLanes independent partial sums.
template <typename F>
[[gnu::always_inline]] inline void lanes_sum(std::int64_t n, F f, float& out1, float& out2) {
  float a[kLanes] = {}, b[kLanes] = {};
  std::int64_t i = 0;
  for (; i + kLanes <= n; i += kLanes)
    for (int j = 0; j < kLanes; ++j) f(i + j, a[j], b[j]);
  float s1 = 0.f, s2 = 0.f;
  for (; i < n; ++i) f(i, s1, s2);
  for (int j = 0; j < kLanes; ++j) s1 += a[j], s2 += b[j];
  out1 = s1;
  out2 = s2;
}

template <typename T>
[[gnu::always_inline]] inline void bn_relu_forward_channel(const T* x, T* y, float w, float bias, std::int64_t B,
                                                           std::int64_t C, std::int64_t HW, double eps,
                                                           std::int64_t c, double& mean_out, double& var_out) {
  double sum = 0.0;
  for (std::int64_t b = 0; b < B; ++b) {
    const T* p = x + (b * C + c) * HW;
    float s = 0.f, unused = 0.f;
    lanes_sum(HW, [p](std::int64_t i, float& acc, float&) { acc += as_float(p[i]); }, s, unused);
    sum += s;
  }
  const double n = static_cast<double>(B * HW);
  const double mean = sum / n;
  const float meanf = static_cast<float>(mean);
  double dev = 0.0;
  for (std::int64_t b = 0; b < B; ++b) {
    const T* p = x + (b * C + c) * HW;
    float s = 0.f, unused = 0.f;
    lanes_sum(HW, [p, meanf](std::int64_t i, float& acc, float&) {
      const float d = as_float(p[i]) - meanf;
      acc += d * d;
    }, s, unused);
    dev += s;
  }
  const double var = dev / n;
  const float invstd = static_cast<float>(1.0 / std::sqrt(var + eps));
  const float scale = w * invstd, shift = bias - meanf * scale;
  const ReluMask mask(scale, shift);
  for (std::int64_t b = 0; b < B; ++b) {
    const T* p = x + (b * C + c) * HW;
    T* q = y + (b * C + c) * HW;
    for (std::int64_t i = 0; i < HW; ++i) {
      const float xv = as_float(p[i]), v = xv * scale + shift;
      q[i] = static_cast<T>(mask.pass(xv) ? (v > 0.f ? v : 0.f) : 0.f);
    }
  }
  mean_out = mean;
  var_out = var;
}

// The backward of the above: g = gy where the mask passes, then
// grad_x = w invstd (g - mean(g) - xhat mean(g xhat)), grad_w = sum(g xhat), grad_b = sum(g).
template <typename T>
[[gnu::always_inline]] inline void bn_relu_backward_channel(const T* x, const T* gy, T* gx, float w, float bias,
                                                            double mean, double var, std::int64_t B, std::int64_t C,
                                                            std::int64_t HW, double eps, std::int64_t c,
                                                            float& grad_w, float& grad_b) {
  const float meanf = static_cast<float>(mean);
  const float invstd = static_cast<float>(1.0 / std::sqrt(var + eps));
  const float scale = w * invstd, shift = bias - meanf * scale;  // as the forward's
  const ReluMask mask(scale, shift);
  double sum_g = 0.0, sum_gd = 0.0;  // sum(g), sum(g (x - mean))
  for (std::int64_t b = 0; b < B; ++b) {
    const std::int64_t o = (b * C + c) * HW;
    const T *px = x + o, *pg = gy + o;
    float sg = 0.f, sgd = 0.f;
    lanes_sum(HW, [=](std::int64_t i, float& s1, float& s2) {
      const float xv = as_float(px[i]);
      const float gv = as_float(pg[i]);  // loaded either way: a select, not a branch
      const float g = mask.pass(xv) ? gv : 0.f;
      s1 += g;
      s2 += g * (xv - meanf);
    }, sg, sgd);
    sum_g += sg;
    sum_gd += sgd;
  }
  const double n = static_cast<double>(B * HW);
  const float a = static_cast<float>(sum_g / n);                              // mean(g)
  const float kd = static_cast<float>(scale * invstd * invstd * sum_gd / n);  // w invstd mean(g xhat) invstd
  for (std::int64_t b = 0; b < B; ++b) {
    const std::int64_t o = (b * C + c) * HW;
    const T *px = x + o, *pg = gy + o;
    T* q = gx + o;
    for (std::int64_t i = 0; i < HW; ++i) {
      const float xv = as_float(px[i]);
      const float gv = as_float(pg[i]);  // loaded either way: a select, not a branch
      const float g = mask.pass(xv) ? gv : 0.f;
      q[i] = static_cast<T>(scale * (g - a) - kd * (xv - meanf));
    }
  }
  grad_w = static_cast<float>(sum_gd * invstd);
  grad_b = static_cast<float>(sum_g);
}

// One clone of both channel loops per instruction set (saga/model/kernels.hpp's choice).
#define SAGA_BN_RELU_CLONE(SUFFIX, TARGET)                                                                   \
  template <typename T>                                                                                    \
  TARGET void bn_relu_forward_##SUFFIX(const T* x, T* y, const float* w, const float* b, std::int64_t B,  \
                                       std::int64_t C, std::int64_t HW, double eps, std::int64_t c0,        \
                                       std::int64_t c1, double* mean, double* var) {                        \
    for (std::int64_t c = c0; c < c1; ++c) bn_relu_forward_channel(x, y, w[c], b[c], B, C, HW, eps, c, mean[c], var[c]); \
  }                                                                                                        \
  template <typename T>                                                                                    \
  TARGET void bn_relu_backward_##SUFFIX(const T* x, const T* gy, T* gx, const float* w, const float* bias,   \
                                        const double* mean, const double* var, std::int64_t B,              \
                                        std::int64_t C, std::int64_t HW, double eps, std::int64_t c0,       \
                                        std::int64_t c1, float* gw, float* gb) {                             \
    for (std::int64_t c = c0; c < c1; ++c)                                                                 \
      bn_relu_backward_channel(x, gy, gx, w[c], bias[c], mean[c], var[c], B, C, HW, eps, c, gw[c], gb[c]); \
  }

SAGA_BN_RELU_CLONE(scalar, )
#if defined(__x86_64__)
SAGA_BN_RELU_CLONE(avx2, __attribute__((target("avx2,fma"))))
#endif
#undef SAGA_BN_RELU_CLONE

#if defined(__x86_64__)
// The AVX-512 clone by hand: GCC does not vectorise the masked reductions of the generic loops.
// bfloat16 is widened on load and rounded to nearest even on store (NaN kept NaN), as c10's.
#define SAGA_AVX512 __attribute__((target("avx512f")))
SAGA_AVX512 inline __m512 load16(const float* p) { return _mm512_loadu_ps(p); }
SAGA_AVX512 inline __m512 load16(const c10::BFloat16* p) {
  const __m256i h = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
  return _mm512_castsi512_ps(_mm512_slli_epi32(_mm512_cvtepu16_epi32(h), 16));
}
SAGA_AVX512 inline void store16(float* p, __m512 v) { _mm512_storeu_ps(p, v); }
SAGA_AVX512 inline void store16(c10::BFloat16* p, __m512 v) {
  __m512i b = _mm512_castps_si512(v);
  const __m512i lsb = _mm512_and_si512(_mm512_srli_epi32(b, 16), _mm512_set1_epi32(1));
  b = _mm512_srli_epi32(_mm512_add_epi32(b, _mm512_add_epi32(lsb, _mm512_set1_epi32(0x7FFF))), 16);
  b = _mm512_mask_mov_epi32(b, _mm512_cmp_ps_mask(v, v, _CMP_UNORD_Q), _mm512_set1_epi32(0x7FC0));
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), _mm512_cvtepi32_epi16(b));
}

template <typename T>
SAGA_AVX512 void bn_relu_forward_avx512(const T* x, T* y, const float* w, const float* bias, std::int64_t B,
                                        std::int64_t C, std::int64_t HW, double eps, std::int64_t c0,
                                        std::int64_t c1, double* mean_out, double* var_out) {
  const double n = static_cast<double>(B * HW);
  for (std::int64_t c = c0; c < c1; ++c) {
    double sum = 0.0;
    for (std::int64_t b = 0; b < B; ++b) {
      const T* p = x + (b * C + c) * HW;
      __m512 a0 = _mm512_setzero_ps(), a1 = _mm512_setzero_ps();
      std::int64_t i = 0;
      for (; i + 32 <= HW; i += 32) a0 = _mm512_add_ps(a0, load16(p + i)), a1 = _mm512_add_ps(a1, load16(p + i + 16));
      for (; i + 16 <= HW; i += 16) a0 = _mm512_add_ps(a0, load16(p + i));
      float s = _mm512_reduce_add_ps(_mm512_add_ps(a0, a1));
      for (; i < HW; ++i) s += as_float(p[i]);
      sum += s;
    }
    const double mean = sum / n;
    const float meanf = static_cast<float>(mean);
    const __m512 vm = _mm512_set1_ps(meanf);
    double dev = 0.0;
    for (std::int64_t b = 0; b < B; ++b) {
      const T* p = x + (b * C + c) * HW;
      __m512 a0 = _mm512_setzero_ps(), a1 = _mm512_setzero_ps();
      std::int64_t i = 0;
      for (; i + 32 <= HW; i += 32) {
        const __m512 d0 = _mm512_sub_ps(load16(p + i), vm), d1 = _mm512_sub_ps(load16(p + i + 16), vm);
        a0 = _mm512_fmadd_ps(d0, d0, a0);
        a1 = _mm512_fmadd_ps(d1, d1, a1);
      }
      for (; i + 16 <= HW; i += 16) {
        const __m512 d0 = _mm512_sub_ps(load16(p + i), vm);
        a0 = _mm512_fmadd_ps(d0, d0, a0);
      }
      float s = _mm512_reduce_add_ps(_mm512_add_ps(a0, a1));
      for (; i < HW; ++i) {
        const float d = as_float(p[i]) - meanf;
        s += d * d;
      }
      dev += s;
    }
    const double var = dev / n;
    const float invstd = static_cast<float>(1.0 / std::sqrt(var + eps));
    const float scale = w[c] * invstd, shift = bias[c] - meanf * scale;
    const ReluMask mask(scale, shift);
    const __m512 vs = _mm512_set1_ps(scale), vh = _mm512_set1_ps(shift), vsign = _mm512_set1_ps(mask.sign),
                 vlim = _mm512_set1_ps(mask.limit), zero = _mm512_setzero_ps();
    for (std::int64_t b = 0; b < B; ++b) {
      const T* p = x + (b * C + c) * HW;
      T* q = y + (b * C + c) * HW;
      std::int64_t i = 0;
      for (; i + 16 <= HW; i += 16) {
        const __m512 xv = load16(p + i);
        const __mmask16 pass = _mm512_cmp_ps_mask(_mm512_mul_ps(vsign, xv), vlim, _CMP_GT_OQ);
        store16(q + i, _mm512_maskz_max_ps(pass, _mm512_fmadd_ps(xv, vs, vh), zero));
      }
      for (; i < HW; ++i) {
        const float xv = as_float(p[i]), v = xv * scale + shift;
        q[i] = static_cast<T>(mask.pass(xv) ? (v > 0.f ? v : 0.f) : 0.f);
      }
    }
    mean_out[c] = mean;
    var_out[c] = var;
  }
}

template <typename T>
SAGA_AVX512 void bn_relu_backward_avx512(const T* x, const T* gy, T* gx, const float* w, const float* bias,
                                         const double* mean, const double* var, std::int64_t B, std::int64_t C,
                                         std::int64_t HW, double eps, std::int64_t c0, std::int64_t c1, float* grad_w,
                                         float* grad_b) {
  const double n = static_cast<double>(B * HW);
  for (std::int64_t c = c0; c < c1; ++c) {
    const float meanf = static_cast<float>(mean[c]);
    const float invstd = static_cast<float>(1.0 / std::sqrt(var[c] + eps));
    const float scale = w[c] * invstd, shift = bias[c] - meanf * scale;  // as the forward's
    const ReluMask mask(scale, shift);
    const __m512 vm = _mm512_set1_ps(meanf), vsign = _mm512_set1_ps(mask.sign), vlim = _mm512_set1_ps(mask.limit);
    double sum_g = 0.0, sum_gd = 0.0;
    for (std::int64_t b = 0; b < B; ++b) {
      const std::int64_t o = (b * C + c) * HW;
      const T *px = x + o, *pg = gy + o;
      __m512 s1 = _mm512_setzero_ps(), s2 = _mm512_setzero_ps();
      std::int64_t i = 0;
      for (; i + 16 <= HW; i += 16) {
        const __m512 xv = load16(px + i);
        const __mmask16 pass = _mm512_cmp_ps_mask(_mm512_mul_ps(vsign, xv), vlim, _CMP_GT_OQ);
        const __m512 g = _mm512_maskz_mov_ps(pass, load16(pg + i));
        s1 = _mm512_add_ps(s1, g);
        s2 = _mm512_fmadd_ps(g, _mm512_sub_ps(xv, vm), s2);
      }
      float sg = _mm512_reduce_add_ps(s1), sgd = _mm512_reduce_add_ps(s2);
      for (; i < HW; ++i) {
        const float xv = as_float(px[i]), gv = as_float(pg[i]);
        const float g = mask.pass(xv) ? gv : 0.f;
        sg += g;
        sgd += g * (xv - meanf);
      }
      sum_g += sg;
      sum_gd += sgd;
    }
    const float a = static_cast<float>(sum_g / n);
    const float kd = static_cast<float>(scale * invstd * invstd * sum_gd / n);
    const __m512 va = _mm512_set1_ps(a), vkd = _mm512_set1_ps(kd), vs = _mm512_set1_ps(scale);
    for (std::int64_t b = 0; b < B; ++b) {
      const std::int64_t o = (b * C + c) * HW;
      const T *px = x + o, *pg = gy + o;
      T* q = gx + o;
      std::int64_t i = 0;
      for (; i + 16 <= HW; i += 16) {
        const __m512 xv = load16(px + i);
        const __mmask16 pass = _mm512_cmp_ps_mask(_mm512_mul_ps(vsign, xv), vlim, _CMP_GT_OQ);
        const __m512 g = _mm512_maskz_mov_ps(pass, load16(pg + i));
        store16(q + i, _mm512_fnmadd_ps(vkd, _mm512_sub_ps(xv, vm), _mm512_mul_ps(vs, _mm512_sub_ps(g, va))));
      }
      for (; i < HW; ++i) {
        const float xv = as_float(px[i]), gv = as_float(pg[i]);
        const float g = mask.pass(xv) ? gv : 0.f;
        q[i] = static_cast<T>(scale * (g - a) - kd * (xv - meanf));
      }
    }
    grad_w[c] = static_cast<float>(sum_gd * invstd);
    grad_b[c] = static_cast<float>(sum_g);
  }
}
#undef SAGA_AVX512
#endif

template <typename T>
void bn_relu_forward(const T* x, T* y, const float* weight, const float* bias, std::int64_t B, std::int64_t C,
                     std::int64_t HW, double eps, double* mean, double* var) {
  const kernels::Isa isa = kernels::best_isa();
  at::parallel_for(0, C, 1, [&](std::int64_t c0, std::int64_t c1) {
#if defined(__x86_64__)
    if (isa == kernels::Isa::kAvx512) return bn_relu_forward_avx512(x, y, weight, bias, B, C, HW, eps, c0, c1, mean, var);
    if (isa == kernels::Isa::kAvx2) return bn_relu_forward_avx2(x, y, weight, bias, B, C, HW, eps, c0, c1, mean, var);
#endif
    bn_relu_forward_scalar(x, y, weight, bias, B, C, HW, eps, c0, c1, mean, var);
  });
}

template <typename T>
void bn_relu_backward(const T* x, const T* gy, T* gx, const float* weight, const float* bias, const double* mean,
                      const double* var, std::int64_t B, std::int64_t C, std::int64_t HW, double eps,
                      float* grad_w, float* grad_b) {
  const kernels::Isa isa = kernels::best_isa();
  at::parallel_for(0, C, 1, [&](std::int64_t c0, std::int64_t c1) {
#if defined(__x86_64__)
    if (isa == kernels::Isa::kAvx512)
      return bn_relu_backward_avx512(x, gy, gx, weight, bias, mean, var, B, C, HW, eps, c0, c1, grad_w, grad_b);
    if (isa == kernels::Isa::kAvx2)
      return bn_relu_backward_avx2(x, gy, gx, weight, bias, mean, var, B, C, HW, eps, c0, c1, grad_w, grad_b);
#endif
    bn_relu_backward_scalar(x, gy, gx, weight, bias, mean, var, B, C, HW, eps, c0, c1, grad_w, grad_b);
  });
}

struct BatchNormReluFunction : public torch::autograd::Function<BatchNormReluFunction> {
  static tensor_list forward(AutogradContext* ctx, const torch::Tensor& input, const torch::Tensor& weight,
                             const torch::Tensor& bias, double eps) {
    const auto x = input.contiguous();
    const std::int64_t B = x.size(0), C = x.size(1), HW = x.size(2) * x.size(3);
    auto y = torch::empty_like(x);
    auto stats = torch::empty({2, C}, x.options().dtype(torch::kFloat64));
    const auto w = weight.to(torch::kFloat).contiguous(), b = bias.to(torch::kFloat).contiguous();
    double* mean = stats.data_ptr<double>();
    if (x.scalar_type() == torch::kFloat)
      bn_relu_forward(x.data_ptr<float>(), y.data_ptr<float>(), w.data_ptr<float>(), b.data_ptr<float>(), B, C, HW,
                      eps, mean, mean + C);
    else
      bn_relu_forward(x.data_ptr<c10::BFloat16>(), y.data_ptr<c10::BFloat16>(), w.data_ptr<float>(),
                      b.data_ptr<float>(), B, C, HW, eps, mean, mean + C);
    ctx->save_for_backward({x, w, b});
    ctx->saved_data["stats"] = stats;
    ctx->saved_data["eps"] = eps;
    const double n = static_cast<double>(B * HW);
    const auto unbiased = stats[1] * (n / std::max(n - 1.0, 1.0));
    auto mean_t = stats[0].to(weight.scalar_type()), var_t = unbiased.to(weight.scalar_type());
    ctx->mark_non_differentiable({mean_t, var_t});
    return {y, mean_t, var_t};
  }

  static tensor_list backward(AutogradContext* ctx, tensor_list grads) {
    const auto saved = ctx->get_saved_variables();
    const auto &x = saved[0], &w = saved[1], &b = saved[2];
    const auto stats = ctx->saved_data["stats"].toTensor();
    const double eps = ctx->saved_data["eps"].toDouble();
    const auto gy = grads[0].to(x.scalar_type()).contiguous();
    const std::int64_t B = x.size(0), C = x.size(1), HW = x.size(2) * x.size(3);
    auto gx = torch::empty_like(x);
    auto gw = torch::empty({C}, w.options()), gb = torch::empty({C}, w.options());
    const double* mean = stats.data_ptr<double>();
    if (x.scalar_type() == torch::kFloat)
      bn_relu_backward(x.data_ptr<float>(), gy.data_ptr<float>(), gx.data_ptr<float>(), w.data_ptr<float>(),
                       b.data_ptr<float>(), mean, mean + C, B, C, HW, eps, gw.data_ptr<float>(), gb.data_ptr<float>());
    else
      bn_relu_backward(x.data_ptr<c10::BFloat16>(), gy.data_ptr<c10::BFloat16>(), gx.data_ptr<c10::BFloat16>(),
                       w.data_ptr<float>(), b.data_ptr<float>(), mean, mean + C, B, C, HW, eps,
                       gw.data_ptr<float>(), gb.data_ptr<float>());
    return {gx, gw, gb, torch::Tensor()};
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

torch::Tensor BatchNormImpl::forward_relu(const torch::Tensor& input) {
  const bool fused = fuse_relu && is_training() && g_sum == nullptr && input.dim() == 4 &&
                     input.size(1) == num_features && weight.defined() && bias.defined() &&
                     (input.scalar_type() == torch::kFloat || input.scalar_type() == torch::kBFloat16) &&
                     input.device().is_cpu() && input.layout() == torch::kStrided && input.numel() > 0;
  if (!fused) {
    auto y = forward(input);
    return y.relu_();  // as torch::nn::ReLU(inplace)
  }
  {
    torch::NoGradGuard no_grad;
    num_batches_tracked += 1;
  }
  const auto out = BatchNormReluFunction::apply(input, weight, bias, eps);
  {
    torch::NoGradGuard no_grad;
    running_mean.mul_(1.0 - momentum).add_(out[1].to(running_mean.scalar_type()), momentum);
    running_var.mul_(1.0 - momentum).add_(out[2].to(running_var.scalar_type()), momentum);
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
