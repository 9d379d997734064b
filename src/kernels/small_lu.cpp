// GCC notes at each lane helper's call that a 32-byte vector would be
// returned differently without AVX: none is, the helpers are always inlined.
// Before the includes: GCC reads the pragma's state at the line it warns
// at, which for the algorithm's templates is in small_lu.hpp.
#if defined(__GNUC__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

#include "kernels/small_lu.hpp"

#include "kernels/lanes.hpp"

namespace aerotune::kernels {
namespace {

// Four of the kLanes matrices, one per vector lane: the lanes g .. g + 3 of
// the layout in small_lu.hpp. Branches become selects of lanes::.
template <class D>
struct FourMatrices {
  using Value = lanes::Complex4;
  using Real = lanes::Lane4;
  using Mask = lanes::Mask4;
  using Index = lanes::Lane4;  // row indices held as doubles
  D* re;
  D* im;
  int n;
  D* pivot_rows;
  D* inverse_re;
  D* inverse_im;

  static AEROTUNE_CLONE_INLINE Real norm(const Value& z) { return z.re * z.re + z.im * z.im; }
  static AEROTUNE_CLONE_INLINE Index index(int i) { return lanes::splat(i); }
  static AEROTUNE_CLONE_INLINE Mask greater(const Real& a, const Real& b) { return a > b; }
  static AEROTUNE_CLONE_INLINE Mask equal(const Index& a, const Index& b) { return a == b; }
  static AEROTUNE_CLONE_INLINE Mask differ(const Index& a, const Index& b) { return a != b; }
  static AEROTUNE_CLONE_INLINE Mask is_zero(const Value& z) { return lanes::is_zero(z); }
  static AEROTUNE_CLONE_INLINE bool any(const Mask& m) { return lanes::any(m); }
  static AEROTUNE_CLONE_INLINE bool all(const Mask& m) { return lanes::all(m); }
  static AEROTUNE_CLONE_INLINE Mask neither(const Mask& a, const Mask& b) { return ~(a | b); }
  template <class T>
  static AEROTUNE_CLONE_INLINE T select(const Mask& m, const T& a, const T& b) {
    return lanes::select(m, a, b);
  }
  static AEROTUNE_CLONE_INLINE Value mul(const Value& a, const Value& b) { return lanes::mul(a, b); }
  static AEROTUNE_CLONE_INLINE Value sub(const Value& a, const Value& b) { return lanes::sub(a, b); }
  static AEROTUNE_CLONE_INLINE Value reciprocal(const Value& z) { return lanes::reciprocal(z); }

  AEROTUNE_CLONE_INLINE std::size_t entry(int i, int j) const {
    return (static_cast<std::size_t>(i) * n + j) * kLanes;
  }
  AEROTUNE_CLONE_INLINE Value at(int i, int j) const {
    return lanes::load(re + entry(i, j), im + entry(i, j));
  }
  AEROTUNE_CLONE_INLINE void set(int i, int j, const Value& v) {
    lanes::store(re + entry(i, j), im + entry(i, j), v);
  }
  AEROTUNE_CLONE_INLINE Index pivot(int k) const {
    return lanes::load(pivot_rows + static_cast<std::size_t>(k) * kLanes);
  }
  AEROTUNE_CLONE_INLINE void set_pivot(int k, const Index& p) {
    lanes::store(pivot_rows + static_cast<std::size_t>(k) * kLanes, p);
  }
  AEROTUNE_CLONE_INLINE Value inverse(int k) const {
    const std::size_t at = static_cast<std::size_t>(k) * kLanes;
    return lanes::load(inverse_re + at, inverse_im + at);
  }
  AEROTUNE_CLONE_INLINE void set_inverse(int k, const Value& v) {
    const std::size_t at = static_cast<std::size_t>(k) * kLanes;
    lanes::store(inverse_re + at, inverse_im + at, v);
  }
};

template <int N>
AEROTUNE_CLONE_INLINE void factor_lanes(int n, double* re, double* im, double* pivot_rows,
                                        double* inverse_re, double* inverse_im) {
  for (int g = 0; g < kLanes; g += 4) {
    FourMatrices<double> m{re + g,         im + g,        n, pivot_rows + g,
                           inverse_re + g, inverse_im + g};
    small_lu_detail::factor<N>(m, n);
  }
}

template <int N>
AEROTUNE_CLONE_INLINE void solve_lanes(int n, const double* re, const double* im,
                                       const double* pivot_rows, const double* inverse_re,
                                       const double* inverse_im, double* x_re, double* x_im) {
  lanes::Complex4 x[kMaxLaneSize];
  for (int g = 0; g < kLanes; g += 4) {
    const FourMatrices<const double> m{re + g,         im + g,        n, pivot_rows + g,
                                       inverse_re + g, inverse_im + g};
    for (int i = 0; i < n; ++i) {
      const std::size_t at = static_cast<std::size_t>(i) * kLanes + g;
      x[i] = lanes::load(x_re + at, x_im + at);
    }
    small_lu_detail::solve<N>(m, n, x);
    for (int i = 0; i < n; ++i) {
      const std::size_t at = static_cast<std::size_t>(i) * kLanes + g;
      lanes::store(x_re + at, x_im + at, x[i]);
    }
  }
}

}  // namespace

// Four plant inputs (a helicopter's four controls) unrolled, other sizes looped.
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

}  // namespace aerotune::kernels
