// Complex arithmetic for inner loops on finite numbers.
//
// std::complex's operators add C99 inf/NaN recovery (__muldc3, __divdc3)
// that costs more than the arithmetic itself in small dense kernels; these
// are the plain formulas (non-finite inputs still give non-finite results).
#pragma once

#include <cmath>
#include <complex>

namespace aerotune::kernels {

// a * b.
inline std::complex<double> complex_mul(const std::complex<double>& a,
                                        const std::complex<double>& b) {
  return {a.real() * b.real() - a.imag() * b.imag(), a.real() * b.imag() + a.imag() * b.real()};
}

// |re| + |im|: a cheap magnitude that is good enough to choose a pivot
// (LAPACK's cabs1).
inline double abs1(const std::complex<double>& z) { return std::abs(z.real()) + std::abs(z.imag()); }

// 1 / z by Smith's method (no overflow for large |z|).
inline std::complex<double> complex_reciprocal(const std::complex<double>& z) {
  if (std::abs(z.real()) >= std::abs(z.imag())) {
    const double r = z.imag() / z.real();
    const double d = z.real() + z.imag() * r;
    return {1.0 / d, -r / d};
  }
  const double r = z.real() / z.imag();
  const double d = z.real() * r + z.imag();
  return {r / d, -1.0 / d};
}

}  // namespace aerotune::kernels
