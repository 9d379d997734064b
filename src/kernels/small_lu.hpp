// LU with partial pivoting of small complex matrices, and its solve: the
// frequency evaluator's closure M = I - U_y P, as many rows as the plant has
// inputs, factored at every frequency of every model.
//
// One algorithm (factor() and solve() below), on two layouts:
// - one matrix, column-major std::complex (lu_factor, lu_solve, SmallLu):
//   the evaluator's point-by-point path;
// - kLanes matrices at once, one per lane, real and imaginary parts apart
//   (lu_factor_lanes, lu_solve_lanes): the whole-grid sweep, four lanes per
//   vector register.
// Every branch of the algorithm is a select between both outcomes, so each
// lane takes its own branch and gets the one-matrix layout's bits; work
// that no lane needs is skipped, as the one-matrix layout skips it. Plain
// loops with the size a compile-time constant up to 4, so that they unroll:
// at these sizes Eigen's blocked LU and its element access cost several
// times the arithmetic.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <vector>

#include "kernels/complex_arithmetic.hpp"
#include "kernels/instruction_sets.hpp"

namespace aerotune::kernels {

using cd = std::complex<double>;

namespace small_lu_detail {

// A layout supplies the value types and their operations as statics
// (Value: complex, Real: its norm, Mask: a comparison, Index: a row
// index), and element access as members: at(i, j) / set(i, j, v),
// pivot(k) / set_pivot(k, p), inverse(k) / set_inverse(k, v).

// LU of the n x n matrix in place: at step k rows k and pivot(k) are
// interchanged, L's multipliers stored below the diagonal, U's reciprocal
// diagonal in inverse(). A zero pivot eliminates nothing and leaves a
// non-finite reciprocal, so the solve gives inf/NaN, as a singular loop
// should; a zero multiplier updates nothing (so inf and NaN in the pivot
// row stay out of the rows it does not touch).
template <int N, class M>
AEROTUNE_CLONE_INLINE void factor(M& m, int size) {
  using Value = typename M::Value;
  using Real = typename M::Real;
  using Mask = typename M::Mask;
  using Index = typename M::Index;
  const int n = N > 0 ? N : size;
  for (int k = 0; k < n; ++k) {
    Real best = M::norm(m.at(k, k));
    Index pivot = M::index(k);
    for (int i = k + 1; i < n; ++i) {
      const Real v = M::norm(m.at(i, k));
      const Mask larger = M::greater(v, best);
      best = M::select(larger, v, best);
      pivot = M::select(larger, M::index(i), pivot);
    }
    m.set_pivot(k, pivot);
    for (int i = k + 1; i < n; ++i) {
      const Mask swap = M::equal(pivot, M::index(i));
      if (!M::any(swap)) continue;
      for (int j = 0; j < n; ++j) {
        const Value u = m.at(k, j), w = m.at(i, j);
        m.set(k, j, M::select(swap, w, u));
        m.set(i, j, M::select(swap, u, w));
      }
    }
    const Value d = m.at(k, k);
    const Value inv = M::reciprocal(d);
    m.set_inverse(k, inv);
    const Mask singular = M::is_zero(d);
    if (M::all(singular)) continue;
    for (int i = k + 1; i < n; ++i) {
      const Value c = m.at(i, k);
      const Value l = M::mul(c, inv);
      m.set(i, k, M::select(singular, c, l));
      const Mask update = M::neither(singular, M::is_zero(l));
      if (!M::any(update)) continue;
      for (int j = k + 1; j < n; ++j) {
        const Value x = m.at(i, j);
        m.set(i, j, M::select(update, M::sub(x, M::mul(l, m.at(k, j))), x));
      }
    }
  }
}

// x := M^-1 x for a factor()-ed matrix: the interchanges, then forward and
// back substitution.
template <int N, class M>
AEROTUNE_CLONE_INLINE void solve(const M& m, int size, typename M::Value* x) {
  using Value = typename M::Value;
  using Mask = typename M::Mask;
  using Index = typename M::Index;
  const int n = N > 0 ? N : size;
  for (int k = 0; k < n; ++k) {
    const Index p = m.pivot(k);
    if (!M::any(M::differ(p, M::index(k)))) continue;
    for (int q = k + 1; q < n; ++q) {
      const Mask swap = M::equal(p, M::index(q));
      const Value u = x[k];
      x[k] = M::select(swap, x[q], u);
      x[q] = M::select(swap, u, x[q]);
    }
  }
  for (int i = 1; i < n; ++i) {
    Value sum = x[i];
    for (int j = 0; j < i; ++j) sum = M::sub(sum, M::mul(m.at(i, j), x[j]));
    x[i] = sum;
  }
  for (int i = n - 1; i >= 0; --i) {
    Value sum = x[i];
    for (int j = i + 1; j < n; ++j) sum = M::sub(sum, M::mul(m.at(i, j), x[j]));
    x[i] = M::mul(sum, m.inverse(i));
  }
}

// One matrix: a[i + j n] = M(i, j), perm[k] the row interchanged at step k.
template <class A, class P, class D>
struct OneMatrix {
  using Value = cd;
  using Real = double;
  using Mask = bool;
  using Index = int;
  A* a;
  int n;
  P* perm;
  D* inverse_diagonal;

  static Real norm(const Value& z) { return std::norm(z); }
  static Index index(int i) { return i; }
  static Mask greater(Real a, Real b) { return a > b; }
  static Mask equal(Index a, Index b) { return a == b; }
  static Mask differ(Index a, Index b) { return a != b; }
  static Mask is_zero(const Value& z) { return z == 0.0; }
  static bool any(Mask m) { return m; }
  static bool all(Mask m) { return m; }
  static Mask neither(Mask a, Mask b) { return !a && !b; }
  template <class T>
  static T select(Mask m, const T& a, const T& b) {
    return m ? a : b;
  }
  static Value mul(const Value& a, const Value& b) { return complex_mul(a, b); }
  static Value sub(const Value& a, const Value& b) { return a - b; }
  static Value reciprocal(const Value& z) { return complex_reciprocal(z); }

  Value at(int i, int j) const { return a[i + j * n]; }
  void set(int i, int j, const Value& v) { a[i + j * n] = v; }
  Index pivot(int k) const { return perm[k]; }
  void set_pivot(int k, Index p) { perm[k] = p; }
  Value inverse(int k) const { return inverse_diagonal[k]; }
  void set_inverse(int k, const Value& v) { inverse_diagonal[k] = v; }
};

}  // namespace small_lu_detail

// factor() of the n x n column-major matrix `a` in place (N > 0: the size;
// N == 0: `size`). Allocation-free.
template <int N>
inline void lu_factor(cd* a, Eigen::Index size, int* perm, cd* inverse_diagonal) {
  small_lu_detail::OneMatrix<cd, int, cd> m{a, static_cast<int>(N > 0 ? N : size), perm,
                                           inverse_diagonal};
  small_lu_detail::factor<N>(m, m.n);
}

// x = M^-1 b for one column, after lu_factor.
template <int N>
inline void lu_solve(const cd* a, Eigen::Index size, const int* perm, const cd* inverse_diagonal,
                     const cd* b, cd* x) {
  const small_lu_detail::OneMatrix<const cd, const int, const cd> m{
      a, static_cast<int>(N > 0 ? N : size), perm, inverse_diagonal};
  for (int i = 0; i < m.n; ++i) x[i] = b[i];
  small_lu_detail::solve<N>(m, m.n, x);
}

// kLanes matrices at once, one per lane, parts apart: entry (i, j) of lane
// l at [(i * n + j) * kLanes + l] of re and im. lu_factor_lanes factors
// them in place, the row interchanged at step k as pivot_rows[k * kLanes +
// l] (a row index, held as a double) and U's reciprocal diagonal as
// inverse_*[k * kLanes + l]; lu_solve_lanes then solves for one right-hand
// side per lane, in place in x ([i * kLanes + l]). n <= kMaxLaneSize. Each
// lane's bits are lu_factor's and lu_solve's for its matrix.
constexpr int kLanes = 16;
constexpr int kMaxLaneSize = 8;
void lu_factor_lanes(int n, double* re, double* im, double* pivot_rows, double* inverse_re,
                     double* inverse_im);
void lu_solve_lanes(int n, const double* re, const double* im, const double* pivot_rows,
                    const double* inverse_re, const double* inverse_im, double* x_re,
                    double* x_im);

// One matrix's factorisation with its storage, sized on first use.
class SmallLu {
 public:
  // The n x n matrix to factor, written in place by the caller (column-major).
  cd* matrix(Eigen::Index n) {
    if (lu_.rows() != n) {
      lu_.resize(n, n);
      perm_.resize(static_cast<std::size_t>(n));
      inverse_diagonal_.resize(n);
    }
    return lu_.data();
  }
  // Factors matrix() in place.
  void factor() {
    const Eigen::Index n = lu_.rows();
    cd* a = lu_.data();
    switch (n) {
      case 1: lu_factor<1>(a, n, perm_.data(), inverse_diagonal_.data()); break;
      case 2: lu_factor<2>(a, n, perm_.data(), inverse_diagonal_.data()); break;
      case 3: lu_factor<3>(a, n, perm_.data(), inverse_diagonal_.data()); break;
      case 4: lu_factor<4>(a, n, perm_.data(), inverse_diagonal_.data()); break;
      default: lu_factor<0>(a, n, perm_.data(), inverse_diagonal_.data()); break;
    }
  }
  // Columns cols[0..ncols) of x = M^-1 rhs (x sized n x rhs.cols() once;
  // its other columns are left as they were).
  void solve_columns(const Eigen::MatrixXcd& rhs, const int* cols, int ncols,
                     Eigen::MatrixXcd& x) const {
    const Eigen::Index n = lu_.rows();
    if (x.rows() != n || x.cols() != rhs.cols()) x.resize(n, rhs.cols());
    for (int q = 0; q < ncols; ++q) solve_column(rhs.col(cols[q]).data(), x.col(cols[q]).data());
  }
  // x = M^-1 rhs, every column.
  void solve(const Eigen::MatrixXcd& rhs, Eigen::MatrixXcd& x) const {
    const Eigen::Index n = lu_.rows();
    if (x.rows() != n || x.cols() != rhs.cols()) x.resize(n, rhs.cols());
    for (Eigen::Index c = 0; c < rhs.cols(); ++c) solve_column(rhs.col(c).data(), x.col(c).data());
  }

 private:
  void solve_column(const cd* b, cd* x) const {
    const Eigen::Index n = lu_.rows();
    const cd* a = lu_.data();
    const int* p = perm_.data();
    const cd* d = inverse_diagonal_.data();
    switch (n) {
      case 1: lu_solve<1>(a, n, p, d, b, x); break;
      case 2: lu_solve<2>(a, n, p, d, b, x); break;
      case 3: lu_solve<3>(a, n, p, d, b, x); break;
      case 4: lu_solve<4>(a, n, p, d, b, x); break;
      default: lu_solve<0>(a, n, p, d, b, x); break;
    }
  }

  Eigen::MatrixXcd lu_;
  Eigen::VectorXcd inverse_diagonal_;
  std::vector<int> perm_;
};

}  // namespace aerotune::kernels
