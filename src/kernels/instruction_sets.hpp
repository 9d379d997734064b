// Instruction-set dispatch for the hot kernels, in one place.
//
// Every kernel keeps a plain scalar path and may add vector ones, all
// rounding alike: no fused multiply-add, and no floating-point sum reordered,
// so every path gives the same bits on every machine. Two ways to add one:
//
// - Hand-written AVX: AEROTUNE_X86_KERNELS says the intrinsics exist;
//   functions defined between AEROTUNE_AVX_BEGIN and AEROTUNE_AVX_END are
//   compiled for AVX and may be called only when cpu_has_avx().
// - AEROTUNE_VECTOR_CLONES before a kernel's definition compiles it twice,
//   for AVX2 and for the baseline, and picks one at load time by the CPU
//   (GCC's target_clones): the compiler's own vectorisation, twice as wide.
//   Empty where target_clones is not available (other compilers, other
//   architectures, ELF without ifunc).
#pragma once

#if defined(__x86_64__) && defined(__GNUC__)
#define AEROTUNE_X86_KERNELS 1
#include <immintrin.h>
#endif

#ifdef AEROTUNE_X86_KERNELS
#ifdef __clang__
#define AEROTUNE_AVX_BEGIN                                   \
  _Pragma("GCC push_options") _Pragma("GCC target(\"avx\")") \
      _Pragma("clang attribute push(__attribute__((target(\"avx\"))), apply_to = function)")
#define AEROTUNE_AVX_END _Pragma("clang attribute pop") _Pragma("GCC pop_options")
#else
#define AEROTUNE_AVX_BEGIN _Pragma("GCC push_options") _Pragma("GCC target(\"avx\")")
#define AEROTUNE_AVX_END _Pragma("GCC pop_options")
#endif
#endif

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define AEROTUNE_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define AEROTUNE_VECTOR_CLONES
#endif

// A helper of an AEROTUNE_VECTOR_CLONES kernel: forced inline, so that each
// clone compiles it for its own instruction set (a helper called out of
// line runs the baseline's code in every clone).
#if defined(__GNUC__)
#define AEROTUNE_CLONE_INLINE inline __attribute__((always_inline))
#else
#define AEROTUNE_CLONE_INLINE inline
#endif

namespace aerotune::kernels {

// Whether this processor runs AVX (checked once).
inline bool cpu_has_avx() {
#ifdef AEROTUNE_X86_KERNELS
  static const bool avx = __builtin_cpu_supports("avx");
  return avx;
#else
  return false;
#endif
}

}  // namespace aerotune::kernels
