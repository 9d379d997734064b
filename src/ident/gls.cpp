#include "aerotune/ident/gls.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "aerotune/core/error.hpp"

namespace aerotune {

const char* to_string(InformationCriterion criterion) {
  switch (criterion) {
    case InformationCriterion::kAic: return "aic";
    case InformationCriterion::kBic: return "bic";
  }
  return "unknown";
}

const char* to_string(GlsTermination termination) {
  switch (termination) {
    case GlsTermination::kConverged: return "converged";
    case GlsTermination::kWhiteNoise: return "white_noise";
    case GlsTermination::kExactFit: return "exact_fit";
    case GlsTermination::kMaxIterations: return "max_iterations";
  }
  return "unknown";
}

void GlsOptions::validate() const {
  if (ar_order < -1) {
    throw InputError(fmt::format("gls.ar_order = {}: must be -1 (automatic) or >= 0", ar_order));
  }
  if (max_ar_order < 0) {
    throw InputError(fmt::format("gls.max_ar_order = {}: must be >= 0", max_ar_order));
  }
  if (max_iterations < 1) {
    throw InputError(fmt::format("gls.max_iterations = {}: must be >= 1", max_iterations));
  }
  if (!(parameter_tolerance > 0.0) || !std::isfinite(parameter_tolerance)) {
    throw InputError(fmt::format("gls.parameter_tolerance = {}: must be finite and > 0",
                                 parameter_tolerance));
  }
}

namespace {

struct LeastSquares {
  Eigen::VectorXd theta;
  Eigen::MatrixXd unscaled_covariance;  // (A^T A)^-1
  double rss = 0.0;
};

// Rank-revealing QR so that an input which does not excite every parameter
// is reported instead of returning a meaningless solution.
LeastSquares least_squares(const Eigen::MatrixXd& a, const Eigen::VectorXd& b, const char* what) {
  const Eigen::Index n = a.cols();
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < n) {
    throw NumericalError(fmt::format(
        "{}: the regressor matrix has rank {} of {}: the input does not excite every "
        "parameter (lower the number of frequencies n or use a richer, longer record)",
        what, qr.rank(), n));
  }
  LeastSquares out;
  out.theta = qr.solve(b);
  // (A^T A)^-1 = P R^-1 R^-T P^T with A P = Q R.
  const Eigen::MatrixXd r = qr.matrixR().topLeftCorner(n, n).triangularView<Eigen::Upper>();
  const Eigen::MatrixXd r_inv =
      r.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(n, n));
  const Eigen::MatrixXd inner = r_inv * r_inv.transpose();
  out.unscaled_covariance = qr.colsPermutation() * inner * qr.colsPermutation().transpose();
  out.rss = (b - a * out.theta).squaredNorm();
  return out;
}

void filter_into(const Eigen::MatrixXd& x, const Eigen::VectorXd& ar, Eigen::MatrixXd& out) {
  const Eigen::Index p = ar.size() - 1;
  const Eigen::Index rows = x.rows() - p;
  out.resize(rows, x.cols());
  out = ar(0) * x.bottomRows(rows);
  for (Eigen::Index i = 1; i <= p; ++i) out += ar(i) * x.middleRows(p - i, rows);
}

double criterion_value(InformationCriterion c, double rss, int order, int rows) {
  const double m = rows;
  const double fit = m * std::log(rss / m);
  return c == InformationCriterion::kAic ? fit + 2.0 * order : fit + order * std::log(m);
}

}  // namespace

Eigen::VectorXd fit_ar(const Eigen::VectorXd& residual, int order, int start, double* rss) {
  const Eigen::Index m = residual.size();
  if (order < 0 || start < order || start >= m) {
    throw InputError(fmt::format("AR fit: order {} with start {} on {} samples is not possible",
                                 order, start, m));
  }
  const Eigen::Index rows = m - start;
  Eigen::VectorXd ar(order + 1);
  ar(0) = 1.0;
  const Eigen::VectorXd target = residual.tail(rows);
  if (order == 0) {
    if (rss) *rss = target.squaredNorm();
    return ar;
  }
  // e(k) = -sum_i d_i e(k-i) + w(k): columns -e(k-i), i = 1..p.
  Eigen::MatrixXd x(rows, order);
  for (int i = 1; i <= order; ++i) x.col(i - 1) = -residual.segment(start - i, rows);
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(x);
  ar.tail(order) = qr.solve(target);
  if (rss) *rss = (target - x * ar.tail(order)).squaredNorm();
  return ar;
}

Eigen::MatrixXd filter_rows_by_ar(const Eigen::MatrixXd& x, const Eigen::VectorXd& ar) {
  if (ar.size() < 1 || x.rows() < ar.size()) {
    throw InputError(fmt::format("AR filter of order {} needs more than {} rows",
                                 ar.size() - 1, x.rows()));
  }
  Eigen::MatrixXd out;
  filter_into(x, ar, out);
  return out;
}

GlsResult solve_gls(const Eigen::MatrixXd& phi, const Eigen::VectorXd& y,
                    const GlsOptions& options) {
  options.validate();
  const Eigen::Index m = y.size();
  const Eigen::Index n = phi.cols();
  if (phi.rows() != m) {
    throw InputError(fmt::format("GLS: {} regressor rows for {} output samples", phi.rows(), m));
  }
  if (!phi.allFinite() || !y.allFinite()) {
    throw InputError("GLS: the regressors or the output contain a non-finite value");
  }
  if (m <= n) {
    throw InputError(fmt::format("GLS: {} samples for {} parameters: need more samples than "
                                 "parameters", m, n));
  }

  GlsResult result;
  const LeastSquares ols = least_squares(phi, y, "ordinary least squares");
  result.ols_theta = ols.theta;
  result.ols_sigma = std::sqrt(ols.rss / static_cast<double>(m - n));
  result.ols_covariance = (ols.rss / static_cast<double>(m - n)) * ols.unscaled_covariance;
  result.theta = result.ols_theta;
  result.covariance = result.ols_covariance;
  result.sigma = result.ols_sigma;
  result.ar = Eigen::VectorXd::Ones(1);
  result.samples_used = static_cast<int>(m);
  GlsSummary& summary = result.summary;

  // Noise-free data: residuals at rounding level carry no noise to model.
  const double exact_level = 1e-26 * std::max(y.squaredNorm(), std::numeric_limits<double>::min());
  if (ols.rss <= exact_level) {
    summary.termination = GlsTermination::kExactFit;
    summary.message = fmt::format(
        "exact fit: OLS residual sum of squares {:.3g} is at rounding level; no noise model",
        ols.rss);
    return result;
  }

  // Noise-model order: given, or the information criterion on the OLS
  // residuals over one common range so the orders are compared fairly.
  int order = options.ar_order;
  const Eigen::VectorXd ols_residual = y - phi * ols.theta;
  if (order < 0) {
    const int cap = static_cast<int>(
        std::min<Eigen::Index>(options.max_ar_order, (m - n - 1) / 4));
    const int rows = static_cast<int>(m - cap);
    double best = std::numeric_limits<double>::infinity();
    order = 0;
    for (int p = 0; p <= cap; ++p) {
      double rss = 0.0;
      fit_ar(ols_residual, p, cap, &rss);
      const double value = criterion_value(options.criterion, std::max(rss, exact_level), p, rows);
      summary.criterion_values.push_back(value);
      if (value < best) {
        best = value;
        order = p;
      }
    }
  }
  if (order >= m - n) {
    throw InputError(fmt::format("GLS: AR order {} leaves no degrees of freedom with {} samples "
                                 "and {} parameters", order, m, n));
  }
  summary.ar_order = order;
  if (order == 0) {
    summary.termination = GlsTermination::kWhiteNoise;
    summary.message = fmt::format(
        "white noise: AR order 0 ({}); the estimate is the OLS fit, sigma {:.6g}",
        options.ar_order < 0 ? fmt::format("chosen by {}", to_string(options.criterion))
                             : std::string("given"),
        result.ols_sigma);
    return result;
  }

  Eigen::MatrixXd phi_f;
  Eigen::MatrixXd y_f;
  Eigen::VectorXd theta = ols.theta;
  Eigen::VectorXd ar;
  LeastSquares fit;
  summary.termination = GlsTermination::kMaxIterations;
  for (int it = 1; it <= options.max_iterations; ++it) {
    const Eigen::VectorXd residual = y - phi * theta;
    ar = fit_ar(residual, order, order, nullptr);
    filter_into(phi, ar, phi_f);
    filter_into(y, ar, y_f);
    fit = least_squares(phi_f, y_f.col(0), "generalised least squares");
    const double step = (fit.theta - theta).norm();
    const double scale = theta.norm();
    theta = fit.theta;
    summary.iterations = it;
    summary.last_step = step;
    if (step <= options.parameter_tolerance * (scale + options.parameter_tolerance)) {
      summary.termination = GlsTermination::kConverged;
      break;
    }
  }
  const Eigen::Index rows = m - order;
  result.theta = theta;
  result.ar = ar;
  result.samples_used = static_cast<int>(rows);
  const double s2 = fit.rss / static_cast<double>(rows - n);
  result.sigma = std::sqrt(s2);
  result.covariance = s2 * fit.unscaled_covariance;
  summary.message = fmt::format(
      "{} after {} GLS pass{} (AR order {}{}), last change {:.3g}; sigma {:.6g} (OLS {:.6g})",
      summary.termination == GlsTermination::kConverged ? "converged" : "iteration cap reached",
      summary.iterations, summary.iterations == 1 ? "" : "es", order,
      options.ar_order < 0 ? fmt::format(", chosen by {}", to_string(options.criterion)) : "",
      summary.last_step, result.sigma, result.ols_sigma);
  return result;
}

}  // namespace aerotune
