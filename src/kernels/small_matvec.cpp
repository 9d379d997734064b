#include "kernels/small_matvec.hpp"

#include <array>
#include <stdexcept>
#include <utility>

#include "kernels/instruction_sets.hpp"

namespace aerotune::kernels {
namespace {

// One double at a time: the portable reference the vector kernels match.
namespace scalar {
struct Ops {
  using Vector = double;
  static constexpr int kWidth = 1;
  static constexpr bool kMaskedTail = false;
  static Vector zero() { return 0.0; }
  static Vector broadcast(double v) { return v; }
  static Vector load(const double* p) { return *p; }
  static void store(double* p, Vector v) { *p = v; }
  static Vector add(Vector u, Vector v) { return u + v; }
  static Vector mul(Vector u, Vector v) { return u * v; }
};
#include "small_matvec_kernel.inc"
}  // namespace scalar

#ifdef AEROTUNE_X86_KERNELS
namespace sse2 {  // part of every x86-64 processor
struct Ops {
  using Vector = __m128d;
  static constexpr int kWidth = 2;
  static constexpr bool kMaskedTail = false;  // one row left over: a double
  static Vector zero() { return _mm_setzero_pd(); }
  static Vector broadcast(double v) { return _mm_set1_pd(v); }
  static Vector load(const double* p) { return _mm_loadu_pd(p); }
  static void store(double* p, Vector v) { _mm_storeu_pd(p, v); }
  static Vector add(Vector u, Vector v) { return _mm_add_pd(u, v); }
  static Vector mul(Vector u, Vector v) { return _mm_mul_pd(u, v); }
};
#include "small_matvec_kernel.inc"
}  // namespace sse2

// Everything defined in this region is compiled for AVX and only called
// after the processor has been checked for it.
AEROTUNE_AVX_BEGIN
namespace avx {
struct Ops {
  using Vector = __m256d;
  static constexpr int kWidth = 4;
  // The first T (1-3) lanes; the others read nothing and are not written.
  static constexpr bool kMaskedTail = true;
  template <int T> static __m256i first_lanes() {
    return _mm256_setr_epi64x(T > 0 ? -1 : 0, T > 1 ? -1 : 0, T > 2 ? -1 : 0, 0);
  }
  template <int T> static Vector load_first(const double* p) {
    return _mm256_maskload_pd(p, first_lanes<T>());
  }
  template <int T> static void store_first(double* p, Vector v) {
    _mm256_maskstore_pd(p, first_lanes<T>(), v);
  }
  static Vector zero() { return _mm256_setzero_pd(); }
  static Vector broadcast(double v) { return _mm256_set1_pd(v); }
  static Vector load(const double* p) { return _mm256_loadu_pd(p); }
  static void store(double* p, Vector v) { _mm256_storeu_pd(p, v); }
  static Vector add(Vector u, Vector v) { return _mm256_add_pd(u, v); }
  static Vector mul(Vector u, Vector v) { return _mm256_mul_pd(u, v); }
};
#include "small_matvec_kernel.inc"
}  // namespace avx
AEROTUNE_AVX_END
#endif

}  // namespace

bool small_matvec_available(MatvecIsa isa) {
  switch (isa) {
    case MatvecIsa::kScalar:
      return true;
#ifdef AEROTUNE_X86_KERNELS
    case MatvecIsa::kSse2:
      return true;
    case MatvecIsa::kAvx:
      return cpu_has_avx();
#endif
    default:
      return false;
  }
}

void small_matvec(MatvecIsa isa, Eigen::Index m, Eigen::Index n, const double* a,
                  Eigen::Index lda, const double* x, double* y) {
  if (m <= 0) return;
  switch (isa) {
#ifdef AEROTUNE_X86_KERNELS
    case MatvecIsa::kAvx:
      if (cpu_has_avx()) {
        avx::matvec<avx::Ops>(m, n, a, lda, x, y);
        return;
      }
      break;
    case MatvecIsa::kSse2:
      sse2::matvec<sse2::Ops>(m, n, a, lda, x, y);
      return;
#endif
    case MatvecIsa::kScalar:
      scalar::matvec<scalar::Ops>(m, n, a, lda, x, y);
      return;
    default:
      break;
  }
  throw std::invalid_argument("small_matvec: instruction set not available on this processor");
}

void small_matvec(Eigen::Index m, Eigen::Index n, const double* a, Eigen::Index lda,
                  const double* x, double* y) {
#ifdef AEROTUNE_X86_KERNELS
  small_matvec(cpu_has_avx() ? MatvecIsa::kAvx : MatvecIsa::kSse2, m, n, a, lda, x, y);
#else
  small_matvec(MatvecIsa::kScalar, m, n, a, lda, x, y);
#endif
}

}  // namespace aerotune::kernels
