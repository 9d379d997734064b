#include "aerotune/lti/hinf_norm.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/lti/frequency_response.hpp"
#include "aerotune/lti/largest_singular_value.hpp"

namespace aerotune {

namespace {

using Complex = std::complex<double>;

// The continuous system of the bilinear map s = (z - 1)/(z + 1).
void bilinear(const StateSpace& d, Eigen::MatrixXd& a, Eigen::MatrixXd& b, Eigen::MatrixXd& c,
              Eigen::MatrixXd& dd) {
  const Eigen::Index n = d.num_states();
  const Eigen::MatrixXd ai = d.a() + Eigen::MatrixXd::Identity(n, n);
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(ai);
  const double rcond = n == 0 ? 1.0 : lu.rcond();
  if (!(rcond > 1e-13)) {
    throw NumericalError("hinf_norm: the discrete system has a pole at (or next to) z = -1");
  }
  const Eigen::MatrixXd inv = lu.inverse();
  a = inv * (d.a() - Eigen::MatrixXd::Identity(n, n));
  b = std::sqrt(2.0) * inv * d.b();
  c = std::sqrt(2.0) * d.c() * inv;
  dd = d.d() - d.c() * inv * d.b();
}

}  // namespace

HinfNorm hinf_norm(const StateSpace& sys, const std::vector<double>& frequencies_rad_s,
                   const HinfNormOptions& options) {
  if (sys.num_inputs() == 0 || sys.num_outputs() == 0) {
    throw InputError("hinf_norm: the system has no inputs or no outputs");
  }
  if (!(options.relative_tolerance > 0.0) || options.max_iterations < 1) {
    throw InputError("hinf_norm: relative_tolerance must be > 0 and max_iterations >= 1");
  }
  const bool discrete = sys.is_discrete();
  const double ts = sys.sample_time();
  Eigen::MatrixXd a, b, c, d;
  if (discrete) {
    bilinear(sys, a, b, c, d);
  } else {
    a = sys.a();
    b = sys.b();
    c = sys.c();
    d = sys.d();
  }
  const Eigen::Index n = a.rows(), m = b.cols(), p = c.rows();
  // Frequencies of the continuous (mapped) system <-> the system's own.
  const auto to_own = [&](double w) { return discrete ? 2.0 * std::atan(w) / ts : w; };
  const auto to_mapped = [&](double w) { return discrete ? std::tan(0.5 * w * ts) : w; };
  const FrequencyResponseEvaluator eval(sys);
  Eigen::MatrixXcd g;
  // sigma_max at mapped frequency w (w = inf: D of the mapped system).
  const auto sigma_at = [&](double w) {
    if (std::isinf(w)) return largest_singular_value(d.cast<Complex>());
    eval.at_rad_s(to_own(w), g);
    const double s = largest_singular_value(g);
    if (std::isnan(s)) throw NumericalError("hinf_norm: the frequency response is not a number");
    return s;
  };

  HinfNorm result;
  double best = -1.0, best_w = 0.0;
  const auto consider = [&](double w) {
    const double s = sigma_at(w);
    if (s > best) {
      best = s;
      best_w = w;
    }
  };
  consider(0.0);
  consider(std::numeric_limits<double>::infinity());
  for (double w : frequencies_rad_s) {
    if (w >= 0.0 && std::isfinite(w) && (!discrete || w * ts < kPi)) consider(to_mapped(w));
  }
  if (n > 0) {
    const Eigen::VectorXcd poles = Eigen::EigenSolver<Eigen::MatrixXd>(a, false).eigenvalues();
    for (Eigen::Index i = 0; i < poles.size(); ++i) {
      const double w = std::abs(poles(i).imag()) > 0.0 ? std::abs(poles(i)) : 0.0;
      if (std::isfinite(w)) consider(w);
    }
  }
  if (std::isinf(best)) {
    result.value = best;
    result.frequency_rad_s = std::isinf(best_w) ? kPi / (discrete ? ts : 1.0) : to_own(best_w);
    result.converged = true;
    return result;
  }

  const Eigen::MatrixXd im = Eigen::MatrixXd::Identity(m, m), ip = Eigen::MatrixXd::Identity(p, p);
  for (int it = 0; it < options.max_iterations && n > 0; ++it) {
    const double gamma = (1.0 + 2.0 * options.relative_tolerance) * best;
    if (!(gamma > 0.0)) break;  // a zero system
    // H(gamma) (Bruinsma and Steinbuch 1990): gamma > largest_singular_value(D) here.
    const Eigen::MatrixXd r = d.transpose() * d - gamma * gamma * im;
    const Eigen::MatrixXd s = d * d.transpose() - gamma * gamma * ip;
    const Eigen::MatrixXd ri = r.inverse(), si = s.inverse();
    Eigen::MatrixXd h(2 * n, 2 * n);
    const Eigen::MatrixXd a11 = a - b * ri * d.transpose() * c;
    h.topLeftCorner(n, n) = a11;
    h.topRightCorner(n, n) = -gamma * b * ri * b.transpose();
    h.bottomLeftCorner(n, n) = gamma * c.transpose() * si * c;
    h.bottomRightCorner(n, n) = -a11.transpose();
    ++result.iterations;
    const Eigen::VectorXcd lambda = Eigen::EigenSolver<Eigen::MatrixXd>(h, false).eigenvalues();
    const double scale = std::max(1.0, h.cwiseAbs().maxCoeff());
    std::vector<double> crossings;
    for (Eigen::Index i = 0; i < lambda.size(); ++i) {
      if (lambda(i).imag() < 0.0) continue;
      if (std::abs(lambda(i).real()) <= 1e-8 * std::max(scale, std::abs(lambda(i)))) {
        crossings.push_back(lambda(i).imag());
      }
    }
    if (crossings.empty()) {
      result.converged = true;
      break;
    }
    std::sort(crossings.begin(), crossings.end());
    // sigma_max - gamma changes sign at each crossing: the level set's
    // intervals lie between consecutive crossings (and from 0 to the first).
    std::vector<double> mids;
    mids.push_back(0.5 * crossings.front());
    for (std::size_t i = 0; i + 1 < crossings.size(); ++i) mids.push_back(0.5 * (crossings[i] + crossings[i + 1]));
    mids.push_back(crossings.back());
    const double before = best;
    for (double w : mids) consider(w);
    if (!(best > before)) {  // the crossings were rounding: nothing above the bound
      result.converged = true;
      break;
    }
  }
  if (n == 0) result.converged = true;
  result.value = best;
  result.frequency_rad_s = std::isinf(best_w) ? (discrete ? kPi / ts : std::numeric_limits<double>::infinity())
                                              : to_own(best_w);
  return result;
}

}  // namespace aerotune
