#include "aerotune/core/constants.hpp"
#include "aerotune/lti/frequency_response.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "aerotune/core/error.hpp"
#include "aerotune/lti/state_blocks.hpp"
#include "lti/modal_residues.hpp"
#include "kernels/complex_arithmetic.hpp"
#include "kernels/instruction_sets.hpp"

namespace aerotune {

namespace {

using Complex = std::complex<double>;
using kernels::complex_mul;
using kernels::complex_reciprocal;
using kernels::abs1;

// The point where G is evaluated for the real frequency w: s = jw or z = exp(jw Ts).
inline Complex frequency_point(double w_rad_s, double ts) {
  if (ts > 0.0) return Complex(std::cos(w_rad_s * ts), std::sin(w_rad_s * ts));
  return Complex(0.0, w_rad_s);
}

}  // namespace

FrequencyResponseEvaluator::FrequencyResponseEvaluator(const StateSpace& sys, Method method)
    : d_(sys.d()), ts_(sys.sample_time()) {
  const int n = sys.num_states();
  const int m = sys.num_inputs();
  Eigen::Index largest = 0;
  for (const std::vector<int>& states : decoupled_blocks(sys.a())) {
    const Eigen::Index k = static_cast<Eigen::Index>(states.size());
    largest = std::max(largest, k);
    // The whole A is kept as it is (not copied through an index list).
    const bool whole = k == n;
    const Eigen::MatrixXd a = whole ? sys.a() : Eigen::MatrixXd(sys.a()(states, states));
    const Eigen::MatrixXd b = whole ? sys.b() : Eigen::MatrixXd(sys.b()(states, Eigen::all));
    const Eigen::MatrixXd c = whole ? sys.c() : Eigen::MatrixXd(sys.c()(Eigen::all, states));
    Block block;
    if (k <= 2) {
      block.h = a;  // already upper Hessenberg: Q = I
      block.qt_b = b;
      block.c_q = c;
    } else {
      // H = Q^T A Q, so C (sI - A)^-1 B = (C Q) (sI - H)^-1 (Q^T B).
      const Eigen::HessenbergDecomposition<Eigen::MatrixXd> hessenberg(a);
      block.h = hessenberg.matrixH();
      const Eigen::MatrixXd q = hessenberg.matrixQ();
      block.qt_b = q.transpose() * b;
      block.c_q = c * q;
    }
    block.modal = method == Method::kAuto &&
                  lti_detail::append_modal_residues(a, b, c, kMaxModalCondition, modes_, residues_);
    modal_blocks_ += block.modal ? 1 : 0;
    blocks_.push_back(std::move(block));
  }
  work_m_.setZero(largest, largest);
  work_x_.setZero(largest, m);
}

AEROTUNE_VECTOR_CLONES
bool FrequencyResponseEvaluator::modal_sum(Complex s, Eigen::MatrixXcd& out, double& terms) const {
  const Eigen::Index pm = d_.size();
  // std::complex is an array of two doubles: out as re, im pairs, column-major like d_.
  double* o = reinterpret_cast<double*>(out.data());
  const double* d = d_.data();
  for (Eigen::Index e = 0; e < pm; ++e) {
    o[2 * e] = d[e];
    o[2 * e + 1] = 0.0;
  }
  const auto unbounded = [&out] {
    out.setConstant(Complex(std::numeric_limits<double>::infinity(), 0.0));
    return false;
  };
  terms = 0.0;  // sum of the terms' sizes, for the cancellation guard
  for (const lti_detail::ModalTerm& mode : modes_) {
    const double* n1 = residues_.data() + static_cast<Eigen::Index>(mode.first) * pm;
    const double wr = s.real() - mode.re, wi = s.imag();
    if (!mode.pair) {
      if (wr == 0.0 && wi == 0.0) return unbounded();  // s is the pole
      const Complex q = complex_reciprocal(Complex(wr, wi));
      terms += mode.size1 * abs1(q);
      for (Eigen::Index e = 0; e < pm; ++e) {
        o[2 * e] += n1[e] * q.real();
        o[2 * e + 1] += n1[e] * q.imag();
      }
      continue;
    }
    // (s - u)^2 + v^2 as (w - jv)(w + jv): near the pole wi - v is formed
    // first, so the small difference is exact rather than cancelled.
    const double v = mode.im;
    const Complex det(wr * wr - (wi - v) * (wi + v), 2.0 * wr * wi);
    if (det == 0.0) return unbounded();
    const Complex beta = complex_reciprocal(det);
    const Complex alpha = complex_mul(Complex(wr, wi), beta);
    terms += mode.size1 * abs1(alpha) + mode.size2 * abs1(beta);
    const double* n2 = n1 + pm;
    for (Eigen::Index e = 0; e < pm; ++e) {
      o[2 * e] += n1[e] * alpha.real() + n2[e] * beta.real();
      o[2 * e + 1] += n1[e] * alpha.imag() + n2[e] * beta.imag();
    }
  }
  return true;
}

void FrequencyResponseEvaluator::at_point(Complex s, Eigen::MatrixXcd& out) const {
  const Eigen::Index m = d_.cols();
  const Eigen::Index p = d_.rows();
  if (out.rows() != p || out.cols() != m) out.resize(p, m);
  const auto all_hessenberg = [&] {
    out = d_.cast<Complex>();
    for (const Block& block : blocks_) {
      if (!add_hessenberg(block, s, out)) return;
    }
  };
  if (modal_blocks_ == 0) return all_hessenberg();
  double terms = 0.0;
  if (!modal_sum(s, out, terms)) return;  // s is a pole: out is +inf
  for (const Block& block : blocks_) {
    if (!block.modal && !add_hessenberg(block, s, out)) return;
  }
  double largest = 0.0;
  const double* o = reinterpret_cast<const double*>(out.data());
  for (Eigen::Index e = 0; e < out.size(); ++e) {
    largest = std::max(largest, std::abs(o[2 * e]) + std::abs(o[2 * e + 1]));
  }
  // Where the modal terms cancel (NaN fails too), the Hessenberg path decides.
  if (!(terms <= kMaxModalCancellation * largest)) all_hessenberg();
}

bool FrequencyResponseEvaluator::add_hessenberg(const Block& block, Complex s,
                                                Eigen::MatrixXcd& out) const {
  const Eigen::MatrixXd& h = block.h;
  const Eigen::Index n = h.rows();
  const Eigen::Index m = block.qt_b.cols();
  const Eigen::Index p = block.c_q.rows();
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
    for (Eigen::Index j = std::max<Eigen::Index>(i - 1, 0); j < n; ++j) row[j] = -h(i, j);
    row[i] += s;
  }
  for (Eigen::Index c = 0; c < m; ++c) {
    for (Eigen::Index k = 0; k < n; ++k) x[c * n + k] = block.qt_b(k, c);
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
      return false;
    }
    const Complex inverse = complex_reciprocal(rk[k]);
    for (Eigen::Index c = 0; c < m; ++c) {
      Complex* xc = x + c * n;
      Complex sum = xc[k];
      for (Eigen::Index j = k + 1; j < n; ++j) sum -= complex_mul(rk[j], xc[j]);
      xc[k] = complex_mul(sum, inverse);
    }
  }

  // G += (C Q) x, C Q real.
  for (Eigen::Index c = 0; c < m; ++c) {
    const Complex* xc = x + c * n;
    for (Eigen::Index i = 0; i < p; ++i) {
      double re = out(i, c).real(), im = out(i, c).imag();
      for (Eigen::Index k = 0; k < n; ++k) {
        const double cik = block.c_q(i, k);
        re += cik * xc[k].real();
        im += cik * xc[k].imag();
      }
      out(i, c) = Complex(re, im);
    }
  }
  return true;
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
