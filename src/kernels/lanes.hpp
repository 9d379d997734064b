// Four doubles operated on lane by lane, for the kernels that run one
// computation at several frequency points at once (one point per lane).
//
// Every operation is the IEEE operation of each lane, and a branch of the
// scalar code is a select between both results, so a lane gets the scalar
// code's bits on any instruction set. The GCC/Clang vector types compile to
// SSE2 pairs, or to AVX registers inside an AEROTUNE_VECTOR_CLONES kernel;
// other compilers get plain arrays. No fused multiply-add: the kernels are
// compiled without FMA, as everywhere in the project.
//
// The vector types' size and alignment differ between instruction sets, so
// they live only in registers and on the stack of one kernel: memory that
// outlives a kernel holds doubles (load and store copy, unaligned), and
// every helper is forced inline into the kernel that calls it.
#pragma once

#include <cstring>

#if defined(__GNUC__)
// GCC's note that 32-byte vectors pass differently with and without AVX:
// these helpers are always inlined, so no call passes one.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace aerotune::kernels::lanes {

#if defined(__GNUC__)
#define AEROTUNE_LANES inline __attribute__((always_inline))
#else
#define AEROTUNE_LANES inline
#endif

#if defined(__GNUC__)
typedef double Lane4 __attribute__((vector_size(32)));
typedef long long Mask4 __attribute__((vector_size(32)));

AEROTUNE_LANES Lane4 splat(double x) { return Lane4{x, x, x, x}; }
AEROTUNE_LANES Lane4 load(const double* p) {
  Lane4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
AEROTUNE_LANES void store(double* p, const Lane4& v) { std::memcpy(p, &v, sizeof v); }
// m ? a : b, lane by lane (m's lanes all ones or all zeros, as comparisons give).
AEROTUNE_LANES Lane4 select(const Mask4& m, const Lane4& a, const Lane4& b) {
  return (Lane4)(((Mask4)a & m) | ((Mask4)b & ~m));
}
#else
struct Lane4 {
  double v[4];
};
struct Mask4 {
  long long v[4];
};
#define AEROTUNE_LANES_OP(op, R)                          \
  AEROTUNE_LANES R operator op(const Lane4& a, const Lane4& b) {   \
    R r;                                                   \
    for (int l = 0; l < 4; ++l) r.v[l] = a.v[l] op b.v[l]; \
    return r;                                              \
  }
AEROTUNE_LANES_OP(+, Lane4)
AEROTUNE_LANES_OP(-, Lane4)
AEROTUNE_LANES_OP(*, Lane4)
AEROTUNE_LANES_OP(/, Lane4)
#undef AEROTUNE_LANES_OP
#define AEROTUNE_LANES_CMP(op)                                           \
  AEROTUNE_LANES Mask4 operator op(const Lane4& a, const Lane4& b) {      \
    Mask4 r;                                                              \
    for (int l = 0; l < 4; ++l) r.v[l] = a.v[l] op b.v[l] ? -1LL : 0LL;   \
    return r;                                                             \
  }
AEROTUNE_LANES_CMP(>)
AEROTUNE_LANES_CMP(>=)
AEROTUNE_LANES_CMP(==)
AEROTUNE_LANES_CMP(!=)
#undef AEROTUNE_LANES_CMP
AEROTUNE_LANES Lane4 operator-(const Lane4& a) { return Lane4{{-a.v[0], -a.v[1], -a.v[2], -a.v[3]}}; }
AEROTUNE_LANES Mask4 operator&(const Mask4& a, const Mask4& b) {
  return Mask4{{a.v[0] & b.v[0], a.v[1] & b.v[1], a.v[2] & b.v[2], a.v[3] & b.v[3]}};
}
AEROTUNE_LANES Mask4 operator|(const Mask4& a, const Mask4& b) {
  return Mask4{{a.v[0] | b.v[0], a.v[1] | b.v[1], a.v[2] | b.v[2], a.v[3] | b.v[3]}};
}
AEROTUNE_LANES Mask4 operator~(const Mask4& a) { return Mask4{{~a.v[0], ~a.v[1], ~a.v[2], ~a.v[3]}}; }
AEROTUNE_LANES Lane4 splat(double x) { return Lane4{{x, x, x, x}}; }
AEROTUNE_LANES Lane4 load(const double* p) { return Lane4{{p[0], p[1], p[2], p[3]}}; }
AEROTUNE_LANES void store(double* p, const Lane4& v) { std::memcpy(p, v.v, sizeof v.v); }
AEROTUNE_LANES Lane4 select(const Mask4& m, const Lane4& a, const Lane4& b) {
  Lane4 r;
  for (int l = 0; l < 4; ++l) r.v[l] = m.v[l] ? a.v[l] : b.v[l];
  return r;
}
#endif

#if defined(__GNUC__)
AEROTUNE_LANES bool any(const Mask4& m) { return (m[0] | m[1] | m[2] | m[3]) != 0; }
AEROTUNE_LANES bool all(const Mask4& m) { return (m[0] & m[1] & m[2] & m[3]) != 0; }
#else
AEROTUNE_LANES bool any(const Mask4& m) { return (m.v[0] | m.v[1] | m.v[2] | m.v[3]) != 0; }
AEROTUNE_LANES bool all(const Mask4& m) { return (m.v[0] & m.v[1] & m.v[2] & m.v[3]) != 0; }
#endif

// |x|, as far as comparisons can tell (-0 stays -0, NaN stays NaN).
AEROTUNE_LANES Lane4 magnitude(const Lane4& x) { return select(x >= splat(0.0), x, -x); }

// A complex number per lane, its parts apart.
struct Complex4 {
  Lane4 re, im;
};
AEROTUNE_LANES Complex4 load(const double* re, const double* im) { return {load(re), load(im)}; }
AEROTUNE_LANES void store(double* re, double* im, const Complex4& z) {
  store(re, z.re);
  store(im, z.im);
}
// std::complex's + and -, part by part.
AEROTUNE_LANES Complex4 add(const Complex4& a, const Complex4& b) {
  return {a.re + b.re, a.im + b.im};
}
AEROTUNE_LANES Complex4 sub(const Complex4& a, const Complex4& b) {
  return {a.re - b.re, a.im - b.im};
}
// r z for a real r: both parts scaled (std::complex's double * complex).
AEROTUNE_LANES Complex4 scale(double r, const Complex4& z) {
  return {splat(r) * z.re, splat(r) * z.im};
}
// complex_mul's formula.
AEROTUNE_LANES Complex4 mul(const Complex4& a, const Complex4& b) {
  return {a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re};
}
AEROTUNE_LANES Complex4 select(const Mask4& m, const Complex4& a, const Complex4& b) {
  return {select(m, a.re, b.re), select(m, a.im, b.im)};
}
// complex_reciprocal's formula (Smith's method): both branches, selected.
AEROTUNE_LANES Complex4 reciprocal(const Complex4& z) {
  const Mask4 real_larger = magnitude(z.re) >= magnitude(z.im);
  const Lane4 r1 = z.im / z.re, d1 = z.re + z.im * r1;
  const Lane4 r2 = z.re / z.im, d2 = z.re * r2 + z.im;
  return {select(real_larger, splat(1.0) / d1, r2 / d2),
          select(real_larger, -r1 / d1, splat(-1.0) / d2)};
}
// Both parts zero (as z == 0.0 for std::complex).
AEROTUNE_LANES Mask4 is_zero(const Complex4& z) { return (z.re == splat(0.0)) & (z.im == splat(0.0)); }

}  // namespace aerotune::kernels::lanes

#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
