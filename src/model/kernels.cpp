#include "kernels.hpp"

#include <cstdlib>

#include <algorithm>
#include <array>
#include <cstring>
#include <utility>

#include "saga/core/error.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SAGA_X86_KERNELS 1
#include <immintrin.h>
#endif

namespace saga::model::kernels {

std::string to_string(Isa isa) {
  switch (isa) {
    case Isa::kScalar: return "scalar";
    case Isa::kAvx2: return "avx2";
    case Isa::kAvx512: return "avx512";
  }
  return "?";
}

namespace {
bool probe(Isa isa) {
  if (isa == Isa::kScalar) return true;
#ifdef SAGA_X86_KERNELS
  __builtin_cpu_init();
  if (isa == Isa::kAvx2) return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  if (isa == Isa::kAvx512) return __builtin_cpu_supports("avx512f");
#endif
  return false;
}
}  // namespace

bool supported(Isa isa) {
  static const bool avx2 = probe(Isa::kAvx2), avx512 = probe(Isa::kAvx512);
  return isa == Isa::kScalar || (isa == Isa::kAvx2 && avx2) || (isa == Isa::kAvx512 && avx512);
}

Isa best_isa() {
  // SAGA_MAX_ISA=scalar|avx2|avx512 caps the choice: the portable kernels measured on an x86
  // machine as an ARM board runs them (docs/performance.md).
  static const Isa best = [] {
    Isa isa = supported(Isa::kAvx512) ? Isa::kAvx512 : supported(Isa::kAvx2) ? Isa::kAvx2 : Isa::kScalar;
    if (const char* cap = std::getenv("SAGA_MAX_ISA"); cap && *cap) {
      const std::string c = cap;
      const Isa limit = c == "scalar" ? Isa::kScalar : c == "avx2" ? Isa::kAvx2 : c == "avx512" ? Isa::kAvx512 : Isa(-1);
      if (limit == Isa(-1)) throw error("SAGA_MAX_ISA must be scalar, avx2 or avx512, got '", c, "'");
      if (static_cast<int>(limit) < static_cast<int>(isa)) isa = limit;
    }
    return isa;
  }();
  return best;
}

namespace {

constexpr int kPanel = 16;  // output columns per packed panel

// Portable: one dot product per output, in the order of k.
void run_scalar(const float* x, int rows, int ldx, const std::vector<float>& w, const std::vector<float>& b, int in,
                int out, float* y, int ldy, bool relu) {
  for (int r = 0; r < rows; ++r) {
    const float* xr = x + static_cast<long>(r) * ldx;
    for (int n = 0; n < out; ++n) {
      const float* wn = w.data() + static_cast<long>(n) * in;
      float s = 0.0f;
      for (int k = 0; k < in; ++k) s += xr[k] * wn[k];
      s += b[static_cast<size_t>(n)];
      y[static_cast<long>(r) * ldy + n] = relu ? std::max(s, 0.0f) : s;
    }
  }
}

#ifdef SAGA_X86_KERNELS

// R rows x one 16-column panel. With fewer than 4 rows the FMA chains are too few to hide the
// FMA latency: U interleaved accumulator sets over k, summed at the end.
template <int R>
__attribute__((target("avx512f"))) void panel_avx512(const float* x, int ldx, int K, const float* w,
                                                      const float* bias, float* y, int ldy, int width, bool relu) {
  constexpr int U = R >= 4 ? 1 : 4;
  __m512 acc[R * U];
  for (int i = 0; i < R * U; ++i) acc[i] = _mm512_setzero_ps();
  int k = 0;
  for (; k + U <= K; k += U) {
    for (int u = 0; u < U; ++u) {
      const __m512 wk = _mm512_loadu_ps(w + kPanel * (k + u));
      for (int r = 0; r < R; ++r)
        acc[r * U + u] = _mm512_fmadd_ps(_mm512_set1_ps(x[static_cast<long>(r) * ldx + k + u]), wk, acc[r * U + u]);
    }
  }
  for (; k < K; ++k) {
    const __m512 wk = _mm512_loadu_ps(w + kPanel * k);
    for (int r = 0; r < R; ++r)
      acc[r * U] = _mm512_fmadd_ps(_mm512_set1_ps(x[static_cast<long>(r) * ldx + k]), wk, acc[r * U]);
  }
  const __m512 b = _mm512_loadu_ps(bias);
  const __mmask16 mask = width >= kPanel ? static_cast<__mmask16>(0xFFFF) : static_cast<__mmask16>((1u << width) - 1);
  for (int r = 0; r < R; ++r) {
    __m512 s = acc[r * U];
    for (int u = 1; u < U; ++u) s = _mm512_add_ps(s, acc[r * U + u]);
    s = _mm512_add_ps(s, b);
    // (maskz: _mm512_max_ps passes an undefined vector GCC 12 warns about)
    if (relu) s = _mm512_maskz_max_ps(static_cast<__mmask16>(0xFFFF), s, _mm512_setzero_ps());
    _mm512_mask_storeu_ps(y + static_cast<long>(r) * ldy, mask, s);
  }
}

// AVX2: 16 ymm registers, so a panel is done as two 8-column halves of up to 12 rows.
template <int R>
__attribute__((target("avx2,fma"))) void half_avx2(const float* x, int ldx, int K, const float* w, const float* bias,
                                                   float* y, int ldy, int width, bool relu) {
  constexpr int U = R >= 4 ? 1 : 4;
  __m256 acc[R * U];
  for (int i = 0; i < R * U; ++i) acc[i] = _mm256_setzero_ps();
  int k = 0;
  for (; k + U <= K; k += U) {
    for (int u = 0; u < U; ++u) {
      const __m256 wk = _mm256_loadu_ps(w + kPanel * (k + u));
      for (int r = 0; r < R; ++r)
        acc[r * U + u] = _mm256_fmadd_ps(_mm256_set1_ps(x[static_cast<long>(r) * ldx + k + u]), wk, acc[r * U + u]);
    }
  }
  for (; k < K; ++k) {
    const __m256 wk = _mm256_loadu_ps(w + kPanel * k);
    for (int r = 0; r < R; ++r)
      acc[r * U] = _mm256_fmadd_ps(_mm256_set1_ps(x[static_cast<long>(r) * ldx + k]), wk, acc[r * U]);
  }
  const __m256 b = _mm256_loadu_ps(bias);
  for (int r = 0; r < R; ++r) {
    __m256 s = acc[r * U];
    for (int u = 1; u < U; ++u) s = _mm256_add_ps(s, acc[r * U + u]);
    s = _mm256_add_ps(s, b);
    if (relu) s = _mm256_max_ps(s, _mm256_setzero_ps());
    float* yr = y + static_cast<long>(r) * ldy;
    if (width >= 8) {
      _mm256_storeu_ps(yr, s);
    } else {
      alignas(32) float tmp[8];
      _mm256_store_ps(tmp, s);
      std::memcpy(yr, tmp, sizeof(float) * static_cast<size_t>(width));
    }
  }
}

using PanelFn = void (*)(const float*, int, int, const float*, const float*, float*, int, int, bool);

constexpr int kMaxRowsAvx512 = 15;  // 15 accumulators + a weight row of the 32 zmm registers
constexpr int kMaxRowsAvx2 = 12;    // 12 + a weight row + a broadcast of the 16 ymm registers

template <int... I>
constexpr std::array<PanelFn, sizeof...(I)> avx512_table(std::integer_sequence<int, I...>) {
  return {&panel_avx512<I + 1>...};
}
template <int... I>
constexpr std::array<PanelFn, sizeof...(I)> avx2_table(std::integer_sequence<int, I...>) {
  return {&half_avx2<I + 1>...};
}
constexpr auto kAvx512 = avx512_table(std::make_integer_sequence<int, kMaxRowsAvx512>{});
constexpr auto kAvx2 = avx2_table(std::make_integer_sequence<int, kMaxRowsAvx2>{});

#endif  // SAGA_X86_KERNELS

}  // namespace

PackedLinear::PackedLinear(const float* weight, const float* bias, int out, int in)
    : in_(in), out_(out), panels_((out + kPanel - 1) / kPanel) {
  if (out <= 0 || in <= 0) throw error("PackedLinear: sizes must be positive, got ", out, " x ", in);
  weight_.assign(weight, weight + static_cast<long>(out) * in);
  bias_.assign(static_cast<size_t>(panels_) * kPanel, 0.0f);
  if (bias) std::copy(bias, bias + out, bias_.begin());
  packed_.assign(static_cast<size_t>(panels_) * in * kPanel, 0.0f);
  for (int n = 0; n < out; ++n)
    for (int k = 0; k < in; ++k)
      packed_[(static_cast<size_t>(n / kPanel) * in + k) * kPanel + n % kPanel] = weight[static_cast<long>(n) * in + k];
}

void PackedLinear::run(const float* x, int rows, int ldx, float* y, int ldy, bool relu, Isa isa) const {
  if (rows <= 0) return;
  if (!supported(isa)) throw error("PackedLinear: this CPU cannot run the ", to_string(isa), " kernel");
#ifdef SAGA_X86_KERNELS
  if (isa == Isa::kAvx512 || isa == Isa::kAvx2) {
    const bool wide = isa == Isa::kAvx512;
    const int max_rows = wide ? kMaxRowsAvx512 : kMaxRowsAvx2;
    for (int p = 0; p < panels_; ++p) {
      const float* w = packed_.data() + static_cast<size_t>(p) * in_ * kPanel;
      const int width = std::min(kPanel, out_ - p * kPanel);
      for (int r0 = 0; r0 < rows; r0 += max_rows) {
        const int R = std::min(max_rows, rows - r0);
        const float* xr = x + static_cast<long>(r0) * ldx;
        float* yr = y + static_cast<long>(r0) * ldy + p * kPanel;
        if (wide) {
          kAvx512[static_cast<size_t>(R - 1)](xr, ldx, in_, w, bias_.data() + p * kPanel, yr, ldy, width, relu);
        } else {
          kAvx2[static_cast<size_t>(R - 1)](xr, ldx, in_, w, bias_.data() + p * kPanel, yr, ldy, std::min(width, 8), relu);
          if (width > 8)
            kAvx2[static_cast<size_t>(R - 1)](xr, ldx, in_, w + 8, bias_.data() + p * kPanel + 8, yr + 8, ldy, width - 8,
                                              relu);
        }
      }
    }
    return;
  }
#endif
  (void)isa;
  run_scalar(x, rows, ldx, weight_, bias_, in_, out_, y, ldy, relu);
}

}  // namespace saga::model::kernels
