#include "aerotune/lti/frequency_response.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "aerotune/error.hpp"
#include "aerotune/lti/complex_arithmetic.hpp"

namespace aerotune {

namespace {

using Complex = std::complex<double>;
constexpr double kTwoPi = 6.28318530717958647692;

// The point where G is evaluated for the real frequency w: s = jw or z = exp(jw Ts).
inline Complex frequency_point(double w_rad_s, double ts) {
  if (ts > 0.0) return Complex(std::cos(w_rad_s * ts), std::sin(w_rad_s * ts));
  return Complex(0.0, w_rad_s);
}

}  // namespace

FrequencyResponseEvaluator::FrequencyResponseEvaluator(const StateSpace& sys)
    : d_(sys.d()), ts_(sys.sample_time()) {
  const int n = sys.num_states();
  const int m = sys.num_inputs();
  const int p = sys.num_outputs();
  if (n > 0) {
    // H = Q^T A Q, so C (sI - A)^-1 B = (C Q) (sI - H)^-1 (Q^T B).
    const Eigen::HessenbergDecomposition<Eigen::MatrixXd> hessenberg(sys.a());
    h_ = hessenberg.matrixH();
    const Eigen::MatrixXd q = hessenberg.matrixQ();
    qt_b_ = q.transpose() * sys.b();
    c_q_ = sys.c() * q;
  } else {
    h_.resize(0, 0);
    qt_b_.resize(0, m);
    c_q_.resize(p, 0);
  }
  work_m_.setZero(n, n);
  work_x_.setZero(n, m);
}

void FrequencyResponseEvaluator::at_point(Complex s, Eigen::MatrixXcd& out) const {
  const Eigen::Index n = h_.rows();
  const Eigen::Index m = qt_b_.cols();
  const Eigen::Index p = c_q_.rows();
  if (out.rows() != p || out.cols() != m) out.resize(p, m);
  // Plain loops over raw storage: at plant sizes (n ~ 10-30) Eigen's
  // expression setup for each short row costs more than its arithmetic.
  // work_m_ holds (sI - H) TRANSPOSED: row i of sI - H is column i here
  // (t + i n), so the row operations of the elimination and the dot
  // products of the back substitution run over contiguous memory. The
  // right-hand sides x are column-major, x + c n.
  Complex* t = work_m_.data();
  Complex* x = work_x_.data();
  for (Eigen::Index i = 0; i < n; ++i) {
    Complex* row = t + i * n;
    for (Eigen::Index j = std::max<Eigen::Index>(i - 1, 0); j < n; ++j) row[j] = -h_(i, j);
    row[i] += s;
  }
  for (Eigen::Index c = 0; c < m; ++c) {
    for (Eigen::Index k = 0; k < n; ++k) x[c * n + k] = qt_b_(k, c);
  }

  // Gaussian elimination with partial pivoting: in a Hessenberg matrix only
  // rows k and k+1 hold nonzeros in column k, so the pivot search and the row
  // swap are between adjacent rows, and each step costs O(n).
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    Complex* rk = t + k * n;
    Complex* rk1 = rk + n;
    if (abs1(rk1[k]) > abs1(rk[k])) {
      for (Eigen::Index j = k; j < n; ++j) std::swap(rk[j], rk1[j]);
      for (Eigen::Index c = 0; c < m; ++c) std::swap(x[c * n + k], x[c * n + k + 1]);
    }
    const Complex pivot = rk[k];
    const Complex below = rk1[k];
    if (pivot == 0.0 || below == 0.0) continue;  // a zero pivot here means below = 0 too
    const Complex l = complex_mul(below, complex_reciprocal(pivot));
    for (Eigen::Index j = k + 1; j < n; ++j) rk1[j] -= complex_mul(l, rk[j]);
    for (Eigen::Index c = 0; c < m; ++c) x[c * n + k + 1] -= complex_mul(l, x[c * n + k]);
  }

  // Back substitution with the upper triangle U: x_k = (b_k - U(k, k+1:) x_{k+1:}) / U(k, k).
  for (Eigen::Index k = n - 1; k >= 0; --k) {
    const Complex* rk = t + k * n;
    if (rk[k] == 0.0) {
      // s is exactly an eigenvalue of A: the response is unbounded there.
      out.setConstant(Complex(std::numeric_limits<double>::infinity(), 0.0));
      return;
    }
    const Complex inverse = complex_reciprocal(rk[k]);
    for (Eigen::Index c = 0; c < m; ++c) {
      Complex* xc = x + c * n;
      Complex sum = xc[k];
      for (Eigen::Index j = k + 1; j < n; ++j) sum -= complex_mul(rk[j], xc[j]);
      xc[k] = complex_mul(sum, inverse);
    }
  }

  // G = D + (C Q) x, C Q real.
  for (Eigen::Index c = 0; c < m; ++c) {
    const Complex* xc = x + c * n;
    for (Eigen::Index i = 0; i < p; ++i) {
      double re = d_(i, c), im = 0.0;
      for (Eigen::Index k = 0; k < n; ++k) {
        const double cik = c_q_(i, k);
        re += cik * xc[k].real();
        im += cik * xc[k].imag();
      }
      out(i, c) = Complex(re, im);
    }
  }
}

void FrequencyResponseEvaluator::at_rad_s(double w, Eigen::MatrixXcd& out) const {
  at_point(frequency_point(w, ts_), out);
}

Eigen::MatrixXcd FrequencyResponseEvaluator::at_rad_s(double w) const {
  Eigen::MatrixXcd out(num_outputs(), num_inputs());
  at_rad_s(w, out);
  return out;
}

std::vector<Eigen::MatrixXcd> FrequencyResponseEvaluator::evaluate(
    const std::vector<double>& frequencies, FrequencyUnit unit) const {
  const double scale = unit == FrequencyUnit::kHz ? kTwoPi : 1.0;
  std::vector<Eigen::MatrixXcd> result(frequencies.size(),
                                       Eigen::MatrixXcd(num_outputs(), num_inputs()));
  for (std::size_t i = 0; i < frequencies.size(); ++i) at_rad_s(scale * frequencies[i], result[i]);
  return result;
}

Eigen::MatrixXcd frequency_response_dense(const StateSpace& sys, double w_rad_s) {
  const int n = sys.num_states();
  const Complex s = frequency_point(w_rad_s, sys.sample_time());
  Eigen::MatrixXcd result = sys.d().cast<Complex>();
  if (n == 0) return result;
  Eigen::MatrixXcd m = -sys.a().cast<Complex>();
  m.diagonal().array() += s;
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(m);
  result += sys.c().cast<Complex>() * lu.solve(sys.b().cast<Complex>());
  return result;
}

std::vector<double> logspace(double f0, double f1, int n) {
  if (!(std::isfinite(f0) && f0 > 0.0 && std::isfinite(f1) && f1 > 0.0)) {
    throw InputError(fmt::format("logspace: end points {} and {} must be finite and > 0", f0, f1));
  }
  if (n < 1) throw InputError(fmt::format("logspace: {} points requested, need >= 1", n));
  std::vector<double> points(n);
  const double l0 = std::log(f0);
  const double l1 = std::log(f1);
  for (int i = 0; i < n; ++i) {
    points[i] = n == 1 ? f0 : std::exp(l0 + (l1 - l0) * static_cast<double>(i) / (n - 1));
  }
  points.front() = f0;
  if (n > 1) points.back() = f1;
  return points;
}

}  // namespace aerotune
