// The frequency evaluator's small LU: the closure M = I - U_y P is sized
// by the plant's inputs (four for a helicopter), factored at every grid
// point of every model.
//
// Eigen's blocked LU and triangular solves cost several times the
// arithmetic at this size, and so does its element access in these short
// loops: plain loops over column-major storage, with the size a
// compile-time constant up to 4 so that the loops unroll. The solve of
// several right-hand sides of a 4 x 4 factorisation also runs two columns
// per AVX register; each column's operations are the scalar solve's, in its
// order, with plain complex products (no fused multiply-add), so every
// instruction set gives the same bits. The grid sweep factors sixteen
// closures at once, four per vector register (the _lanes functions).
#pragma once

#include <Eigen/Core>
#include <complex>
#include <utility>

#include "aerotune/lti/complex_arithmetic.hpp"

namespace aerotune::closure_lu {

using cd = std::complex<double>;

// LU with partial pivoting, in place: a[i + j n] = LU(i, j), row k swapped
// with perm[k] at step k, and U's reciprocal diagonal. Allocation-free.
template <int N>  // N > 0: the size; N == 0: the size is `size`
inline void lu_factor(cd* a, Eigen::Index size, int* perm, cd* inverse_diagonal) {
  const Eigen::Index n = N > 0 ? N : size;  // a[i + j n] = LU(i, j)
  for (Eigen::Index k = 0; k < n; ++k) {
    cd* col_k = a + k * n;
    Eigen::Index pivot = k;
    double best = std::norm(col_k[k]);
    for (Eigen::Index i = k + 1; i < n; ++i) {
      const double v = std::norm(col_k[i]);
      if (v > best) {
        best = v;
        pivot = i;
      }
    }
    perm[k] = static_cast<int>(pivot);
    if (pivot != k) {
      for (Eigen::Index j = 0; j < n; ++j) std::swap(a[k + j * n], a[pivot + j * n]);
    }
    const cd d = col_k[k];
    // Singular: a non-finite reciprocal, so the solve gives inf/NaN, as a
    // singular loop should.
    const cd inv = complex_reciprocal(d);
    inverse_diagonal[k] = inv;
    if (d == 0.0) continue;
    for (Eigen::Index i = k + 1; i < n; ++i) {
      const cd l = complex_mul(col_k[i], inv);
      col_k[i] = l;
      if (l != 0.0) {
        for (Eigen::Index j = k + 1; j < n; ++j) a[i + j * n] -= complex_mul(l, a[k + j * n]);
      }
    }
  }
}

// One column: row interchanges, then forward and back substitution.
template <int N>
inline void lu_solve(const cd* a, Eigen::Index size, const int* perm,
                     const cd* inverse_diagonal, const cd* b, cd* x) {
  const Eigen::Index n = N > 0 ? N : size;
  for (Eigen::Index i = 0; i < n; ++i) x[i] = b[i];
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Index p = perm[k];
    if (p != k) std::swap(x[k], x[p]);
  }
  for (Eigen::Index i = 1; i < n; ++i) {
    cd sum = x[i];
    for (Eigen::Index j = 0; j < i; ++j) sum -= complex_mul(a[i + j * n], x[j]);
    x[i] = sum;
  }
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    cd sum = x[i];
    for (Eigen::Index j = i + 1; j < n; ++j) sum -= complex_mul(a[i + j * n], x[j]);
    x[i] = complex_mul(sum, inverse_diagonal[i]);
  }
}

enum class Isa { kScalar, kAvx };
bool available(Isa isa);

// Columns cols[0..ncols) of x = M^-1 b for a 4 x 4 M factored by
// lu_factor<4> (a, perm, inverse_diagonal); b and x column-major with
// leading dimensions ldb and ldx (>= 4). Column by column, lu_solve<4>'s
// bits. The widest available instruction set, or the one named (it must be
// available).
void solve4_columns(const cd* a, const int* perm, const cd* inverse_diagonal, const cd* b,
                    Eigen::Index ldb, const int* cols, int ncols, cd* x, Eigen::Index ldx);
void solve4_columns(Isa isa, const cd* a, const int* perm, const cd* inverse_diagonal,
                    const cd* b, Eigen::Index ldb, const int* cols, int ncols, cd* x,
                    Eigen::Index ldx);

// Sixteen matrices at once, one per lane, parts apart: entry (i, j) of lane
// l at [(i * n + j) * kLanes + l] of re and im. lu_factor_lanes factors
// them in place like lu_factor<0>, lane by lane: the same pivots, the same
// skips of a zero pivot and of a zero multiplier, the same bits, with each
// lane's row interchanges as pivot_rows[k * kLanes + l] (a row index, held
// as a double) and U's reciprocal diagonal as inverse_*[k * kLanes + l].
// lu_solve_lanes then solves for one right-hand side per lane, in place in
// x ([i * kLanes + l]), like lu_solve<0>. n <= kMaxLaneSize.
constexpr int kLanes = 16;
constexpr int kMaxLaneSize = 8;
void lu_factor_lanes(int n, double* re, double* im, double* pivot_rows, double* inverse_re,
                     double* inverse_im);
void lu_solve_lanes(int n, const double* re, const double* im, const double* pivot_rows,
                    const double* inverse_re, const double* inverse_im, double* x_re,
                    double* x_im);

}  // namespace aerotune::closure_lu
