#pragma once
// SAGA_CLONES: a function compiled for AVX-512, AVX2 and the baseline, the best chosen at load
// time (GCC and Clang target_clones on x86-64; nothing elsewhere). The build's default flags
// target plain x86-64; loops written lane-wise under it run wider where the CPU has more.
#if defined(__x86_64__) && defined(__has_attribute)
#if __has_attribute(target_clones)
#define SAGA_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#endif
#endif
#ifndef SAGA_CLONES
#define SAGA_CLONES
#endif
