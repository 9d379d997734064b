#include "architecture/closure_lu.hpp"

#include <stdexcept>

#include "lti/instruction_sets.hpp"
#include "lti/lanes.hpp"

// GCC notes at each lane helper's call that a 32-byte vector would be
// returned differently without AVX: none is, the helpers are always inlined.
#if defined(__GNUC__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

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

namespace {

// Selects instead of branches: each lane's pivot, interchange and skips are
// lu_factor's, its arithmetic complex_mul's and complex_reciprocal's.
template <int N>
AEROTUNE_CLONE_INLINE void factor_lanes(int size, double* ar, double* ai, double* pivot_rows,
                         double* inverse_re, double* inverse_im) {
  using namespace lanes;
  const int n = N > 0 ? N : size;
  const auto at = [n](int i, int j) { return (static_cast<std::size_t>(i) * n + j) * kLanes; };
  for (int g = 0; g < kLanes; g += 4) {
    for (int k = 0; k < n; ++k) {
      const std::size_t kk = at(k, k) + g;
      Complex4 p = load(ar + kk, ai + kk);
      Lane4 best = p.re * p.re + p.im * p.im;  // std::norm
      Lane4 piv = splat(k);
      for (int i = k + 1; i < n; ++i) {
        const Complex4 c = load(ar + at(i, k) + g, ai + at(i, k) + g);
        const Lane4 v = c.re * c.re + c.im * c.im;
        const Mask4 larger = v > best;
        best = select(larger, v, best);
        piv = select(larger, splat(i), piv);
      }
      store(pivot_rows + static_cast<std::size_t>(k) * kLanes + g, piv);
      for (int i = k + 1; i < n; ++i) {  // row interchange where the lane's pivot is row i
        const Mask4 swap = piv == splat(i);
        if (!any(swap)) continue;
        for (int j = 0; j < n; ++j) {
          const std::size_t a = at(k, j) + g, b = at(i, j) + g;
          const Complex4 u = load(ar + a, ai + a), v = load(ar + b, ai + b);
          store(ar + a, ai + a, select(swap, v, u));
          store(ar + b, ai + b, select(swap, u, v));
        }
      }
      p = load(ar + kk, ai + kk);
      const Complex4 inv = reciprocal(p);
      store(inverse_re + static_cast<std::size_t>(k) * kLanes + g,
            inverse_im + static_cast<std::size_t>(k) * kLanes + g, inv);
      const Mask4 singular = is_zero(p);  // a zero pivot: nothing is eliminated
      for (int i = k + 1; i < n; ++i) {
        const std::size_t ik = at(i, k) + g;
        const Complex4 c = load(ar + ik, ai + ik);
        const Complex4 l = mul(c, inv);
        store(ar + ik, ai + ik, select(singular, c, l));
        const Mask4 update = ~(singular | is_zero(l));  // a zero multiplier updates nothing
        for (int j = k + 1; j < n; ++j) {
          const std::size_t ij = at(i, j) + g, kj = at(k, j) + g;
          const Complex4 x = load(ar + ij, ai + ij);
          const Complex4 t = mul(l, load(ar + kj, ai + kj));
          store(ar + ij, ai + ij, select(update, sub(x, t), x));
        }
      }
    }
  }
}

template <int N>
AEROTUNE_CLONE_INLINE void solve_lanes(int size, const double* ar, const double* ai, const double* pivot_rows,
                        const double* inverse_re, const double* inverse_im, double* xr,
                        double* xi) {
  using namespace lanes;
  const int n = N > 0 ? N : size;
  const auto at = [n](int i, int j) { return (static_cast<std::size_t>(i) * n + j) * kLanes; };
  Complex4 x[kMaxLaneSize];
  for (int g = 0; g < kLanes; g += 4) {
    for (int i = 0; i < n; ++i) {
      x[i] = load(xr + static_cast<std::size_t>(i) * kLanes + g,
                  xi + static_cast<std::size_t>(i) * kLanes + g);
    }
    for (int k = 0; k < n; ++k) {
      const Lane4 piv = load(pivot_rows + static_cast<std::size_t>(k) * kLanes + g);
      if (!any(piv != splat(k))) continue;  // no lane of the four interchanges row k
      for (int p = k + 1; p < n; ++p) {
        const Mask4 swap = piv == splat(p);
        const Complex4 u = x[k];
        x[k] = select(swap, x[p], u);
        x[p] = select(swap, u, x[p]);
      }
    }
    for (int i = 1; i < n; ++i) {
      Complex4 sum = x[i];
      for (int j = 0; j < i; ++j) {
        const Complex4 t = mul(load(ar + at(i, j) + g, ai + at(i, j) + g), x[j]);
        sum = sub(sum, t);
      }
      x[i] = sum;
    }
    for (int i = n - 1; i >= 0; --i) {
      Complex4 sum = x[i];
      for (int j = i + 1; j < n; ++j) {
        const Complex4 t = mul(load(ar + at(i, j) + g, ai + at(i, j) + g), x[j]);
        sum = sub(sum, t);
      }
      const std::size_t d = static_cast<std::size_t>(i) * kLanes + g;
      x[i] = mul(sum, load(inverse_re + d, inverse_im + d));
    }
    for (int i = 0; i < n; ++i) {
      store(xr + static_cast<std::size_t>(i) * kLanes + g,
            xi + static_cast<std::size_t>(i) * kLanes + g, x[i]);
    }
  }
}


}  // namespace

// The closure of a helicopter's four actuators unrolled, other sizes looped.
AEROTUNE_VECTOR_CLONES void lu_factor_lanes(int n, double* re, double* im, double* pivot_rows,
                                            double* inverse_re, double* inverse_im) {
  if (n == 4) {
    factor_lanes<4>(n, re, im, pivot_rows, inverse_re, inverse_im);
  } else {
    factor_lanes<0>(n, re, im, pivot_rows, inverse_re, inverse_im);
  }
}

AEROTUNE_VECTOR_CLONES void lu_solve_lanes(int n, const double* re, const double* im,
                                           const double* pivot_rows, const double* inverse_re,
                                           const double* inverse_im, double* x_re, double* x_im) {
  if (n == 4) {
    solve_lanes<4>(n, re, im, pivot_rows, inverse_re, inverse_im, x_re, x_im);
  } else {
    solve_lanes<0>(n, re, im, pivot_rows, inverse_re, inverse_im, x_re, x_im);
  }
}

}  // namespace aerotune::closure_lu
