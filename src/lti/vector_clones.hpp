// AEROTUNE_VECTOR_CLONES before a hot kernel's definition compiles it twice,
// for AVX2 and for the baseline instruction set, and picks one at load time
// by the CPU (GCC's target_clones). The AVX2 clone vectorises twice as wide.
// Neither enables FMA, and the compiler does not reorder floating-point
// sums without -ffast-math, so both clones round exactly alike: the results
// are the same bits on every machine.
// Empty where target_clones is not available (other compilers, other
// architectures, ELF without ifunc).
#pragma once

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define AEROTUNE_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define AEROTUNE_VECTOR_CLONES
#endif
