#pragma once
// This core's FP32 multiply-add peak, measured: 12 (AVX2, 8-wide) or 16 (AVX-512, 16-wide) independent
// FMA chains, more than the 8 that cover the latency of two FMA pipes. A network's
// effective rate (its MACs over its time) is reported against this (perf/compare.sh,
// BM_Fp32PeakOneCore).
#include <immintrin.h>

#include <chrono>
#include <cstdint>

namespace saga::bench {

// Sixteen named accumulators (an array would live on the stack and chain through store
// forwarding); the asm statements keep them in registers and stop the compiler from folding the loop.
#define SAGA_FMA_CHAINS(V, SET, FMA, ADD, FIRST)                                                          \
  V c0 = SET(1.000f), c1 = SET(1.001f), c2 = SET(1.002f), c3 = SET(1.003f), c4 = SET(1.004f), c5 = SET(1.005f), \
    c6 = SET(1.006f), c7 = SET(1.007f), c8 = SET(1.008f), c9 = SET(1.009f), c10 = SET(1.010f),             \
    c11 = SET(1.011f), c12 = SET(1.012f), c13 = SET(1.013f), c14 = SET(1.014f), c15 = SET(1.015f);         \
  const V a = SET(0.999999f), b = SET(1e-7f);                                                            \
  for (std::int64_t i = 0; i < iters; ++i) {                                                              \
    c0 = FMA(c0, a, b); c1 = FMA(c1, a, b); c2 = FMA(c2, a, b); c3 = FMA(c3, a, b);                       \
    c4 = FMA(c4, a, b); c5 = FMA(c5, a, b); c6 = FMA(c6, a, b); c7 = FMA(c7, a, b);                       \
    c8 = FMA(c8, a, b); c9 = FMA(c9, a, b); c10 = FMA(c10, a, b); c11 = FMA(c11, a, b);                   \
    c12 = FMA(c12, a, b); c13 = FMA(c13, a, b); c14 = FMA(c14, a, b); c15 = FMA(c15, a, b);               \
    asm volatile("" : "+v"(c0), "+v"(c1), "+v"(c2), "+v"(c3), "+v"(c4), "+v"(c5), "+v"(c6), "+v"(c7));     \
    asm volatile("" : "+v"(c8), "+v"(c9), "+v"(c10), "+v"(c11), "+v"(c12), "+v"(c13), "+v"(c14), "+v"(c15)); \
  }                                                                                                       \
  const V s = ADD(ADD(ADD(ADD(c0, c1), ADD(c2, c3)), ADD(ADD(c4, c5), ADD(c6, c7))),                        \
                  ADD(ADD(ADD(c8, c9), ADD(c10, c11)), ADD(ADD(c12, c13), ADD(c14, c15))));                 \
  return FIRST(s)

// AVX2 has 16 ymm registers: 12 chains and the two constants fit, 16 would spill.
__attribute__((target("avx2,fma"))) inline float fma_avx2(std::int64_t iters) {
  __m256 c0 = _mm256_set1_ps(1.000f), c1 = _mm256_set1_ps(1.001f), c2 = _mm256_set1_ps(1.002f),
         c3 = _mm256_set1_ps(1.003f), c4 = _mm256_set1_ps(1.004f), c5 = _mm256_set1_ps(1.005f),
         c6 = _mm256_set1_ps(1.006f), c7 = _mm256_set1_ps(1.007f), c8 = _mm256_set1_ps(1.008f),
         c9 = _mm256_set1_ps(1.009f), c10 = _mm256_set1_ps(1.010f), c11 = _mm256_set1_ps(1.011f);
  const __m256 a = _mm256_set1_ps(0.999999f), b = _mm256_set1_ps(1e-7f);
  for (std::int64_t i = 0; i < iters; ++i) {
    c0 = _mm256_fmadd_ps(c0, a, b); c1 = _mm256_fmadd_ps(c1, a, b); c2 = _mm256_fmadd_ps(c2, a, b);
    c3 = _mm256_fmadd_ps(c3, a, b); c4 = _mm256_fmadd_ps(c4, a, b); c5 = _mm256_fmadd_ps(c5, a, b);
    c6 = _mm256_fmadd_ps(c6, a, b); c7 = _mm256_fmadd_ps(c7, a, b); c8 = _mm256_fmadd_ps(c8, a, b);
    c9 = _mm256_fmadd_ps(c9, a, b); c10 = _mm256_fmadd_ps(c10, a, b); c11 = _mm256_fmadd_ps(c11, a, b);
    asm volatile("" : "+x"(c0), "+x"(c1), "+x"(c2), "+x"(c3), "+x"(c4), "+x"(c5));
    asm volatile("" : "+x"(c6), "+x"(c7), "+x"(c8), "+x"(c9), "+x"(c10), "+x"(c11));
  }
  const __m256 s = _mm256_add_ps(_mm256_add_ps(_mm256_add_ps(_mm256_add_ps(c0, c1), _mm256_add_ps(c2, c3)),
                                               _mm256_add_ps(_mm256_add_ps(c4, c5), _mm256_add_ps(c6, c7))),
                                 _mm256_add_ps(_mm256_add_ps(c8, c9), _mm256_add_ps(c10, c11)));
  return _mm256_cvtss_f32(s);
}
constexpr int kAvx2Chains = 12, kAvx512Chains = 16;

__attribute__((target("avx512f"))) inline float fma_avx512(std::int64_t iters) {
  SAGA_FMA_CHAINS(__m512, _mm512_set1_ps, _mm512_fmadd_ps, _mm512_add_ps, _mm512_cvtss_f32);
}
#undef SAGA_FMA_CHAINS

inline bool has_avx512() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f");
}

// G multiply-adds per second of one thread; lanes = 8 (AVX2) or 16 (AVX-512, where the CPU has it).
inline double peak_gmacs(int lanes, double seconds = 0.2) {
  const std::int64_t iters = 1 << 20;
  volatile float sink = 0.0f;
  const auto t0 = std::chrono::steady_clock::now();
  std::int64_t done = 0;
  double elapsed = 0.0;
  do {
    sink = sink + (lanes == 16 ? fma_avx512(iters) : fma_avx2(iters));
    done += iters;
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  } while (elapsed < seconds);
  return static_cast<double>(done) * (lanes == 16 ? kAvx512Chains : kAvx2Chains) * lanes / elapsed / 1e9;
}

}  // namespace saga::bench
