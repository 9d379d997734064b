#include "architecture/closure_lu.hpp"

#include <stdexcept>

#include "lti/instruction_sets.hpp"

namespace aerotune::closure_lu {
namespace {

void solve4_scalar(const cd* a, const int* perm, const cd* inverse_diagonal, const cd* b,
                   Eigen::Index ldb, const int* cols, int ncols, cd* x, Eigen::Index ldx) {
  for (int q = 0; q < ncols; ++q) {
    lu_solve<4>(a, 4, perm, inverse_diagonal, b + cols[q] * ldb, x + cols[q] * ldx);
  }
}

#ifdef AEROTUNE_X86_KERNELS
// Compiled for AVX, called only after the processor has been checked.
AEROTUNE_AVX_BEGIN
// c * v for a complex c and the two complex values of v: per value
// (cr vr - ci vi, cr vi + ci vr), complex_mul's products and sums (the
// order of a product's factors and of a sum's two terms does not change a
// rounded result).
inline __m256d mul_by(cd c, __m256d v) {
  const __m256d cr = _mm256_set1_pd(c.real()), ci = _mm256_set1_pd(c.imag());
  return _mm256_addsub_pd(_mm256_mul_pd(cr, v), _mm256_mul_pd(ci, _mm256_permute_pd(v, 0x5)));
}

inline __m256d load_pair(const cd* first, const cd* second) {
  return _mm256_insertf128_pd(
      _mm256_castpd128_pd256(_mm_loadu_pd(reinterpret_cast<const double*>(first))),
      _mm_loadu_pd(reinterpret_cast<const double*>(second)), 1);
}

inline void store_pair(__m256d v, cd* first, cd* second) {
  _mm_storeu_pd(reinterpret_cast<double*>(first), _mm256_castpd256_pd128(v));
  _mm_storeu_pd(reinterpret_cast<double*>(second), _mm256_extractf128_pd(v, 1));
}

// Two columns at a time, one register per row holding both; lu_solve<4>'s
// steps on each.
void solve4_avx(const cd* a, const int* perm, const cd* inverse_diagonal, const cd* b,
                Eigen::Index ldb, const int* cols, int ncols, cd* x, Eigen::Index ldx) {
  int q = 0;
  for (; q + 1 < ncols; q += 2) {
    const cd* b0 = b + cols[q] * ldb;
    const cd* b1 = b + cols[q + 1] * ldb;
    __m256d r[4];
    for (int i = 0; i < 4; ++i) r[i] = load_pair(b0 + i, b1 + i);
    for (int k = 0; k < 4; ++k) {
      const int p = perm[k];
      if (p != k) std::swap(r[k], r[p]);
    }
    for (int i = 1; i < 4; ++i) {
      for (int j = 0; j < i; ++j) r[i] = _mm256_sub_pd(r[i], mul_by(a[i + 4 * j], r[j]));
    }
    for (int i = 3; i >= 0; --i) {
      for (int j = i + 1; j < 4; ++j) r[i] = _mm256_sub_pd(r[i], mul_by(a[i + 4 * j], r[j]));
      r[i] = mul_by(inverse_diagonal[i], r[i]);
    }
    cd* x0 = x + cols[q] * ldx;
    cd* x1 = x + cols[q + 1] * ldx;
    for (int i = 0; i < 4; ++i) store_pair(r[i], x0 + i, x1 + i);
  }
  if (q < ncols) solve4_scalar(a, perm, inverse_diagonal, b, ldb, cols + q, 1, x, ldx);
}
AEROTUNE_AVX_END
#endif

}  // namespace

bool available(Isa isa) { return isa == Isa::kScalar || cpu_has_avx(); }

void solve4_columns(Isa isa, const cd* a, const int* perm, const cd* inverse_diagonal,
                    const cd* b, Eigen::Index ldb, const int* cols, int ncols, cd* x,
                    Eigen::Index ldx) {
  if (!available(isa)) {
    throw std::invalid_argument("closure_lu::solve4_columns: the instruction set is absent");
  }
#ifdef AEROTUNE_X86_KERNELS
  if (isa == Isa::kAvx) {
    solve4_avx(a, perm, inverse_diagonal, b, ldb, cols, ncols, x, ldx);
    return;
  }
#endif
  solve4_scalar(a, perm, inverse_diagonal, b, ldb, cols, ncols, x, ldx);
}

void solve4_columns(const cd* a, const int* perm, const cd* inverse_diagonal, const cd* b,
                    Eigen::Index ldb, const int* cols, int ncols, cd* x, Eigen::Index ldx) {
  solve4_columns(cpu_has_avx() ? Isa::kAvx : Isa::kScalar, a, perm, inverse_diagonal, b, ldb, cols,
                 ncols, x, ldx);
}

}  // namespace aerotune::closure_lu
