#include "aerotune/ident/parameter_accuracy.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "aerotune/core/error.hpp"

namespace aerotune {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// An eigenvalue of the unit-diagonal information matrix below this
// fraction of the largest is a direction the data do not determine, and a
// parameter with a component above kNullComponent along it is undetermined.
constexpr double kNullEigenvalue = 1e-10;
constexpr double kNullComponent = 1e-3;

double percent(double bound, double value) {
  if (bound == 0.0) return 0.0;
  return value == 0.0 ? kInf : 100.0 * bound / std::abs(value);
}

}  // namespace

void AccuracyOptions::validate() const {
  if (!(correlation_threshold > 0.0 && correlation_threshold <= 1.0)) {
    throw InputError(fmt::format("correlation_threshold: {} is not in (0, 1]", correlation_threshold));
  }
  if (!(cramer_rao_guide > 0.0) || !std::isfinite(cramer_rao_guide)) {
    throw InputError(fmt::format("cramer_rao_guide: {} is not a positive fraction", cramer_rao_guide));
  }
  if (!(insensitivity_guide > 0.0) || !std::isfinite(insensitivity_guide)) {
    throw InputError(fmt::format("insensitivity_guide: {} is not a positive fraction", insensitivity_guide));
  }
}

ParameterAccuracy parameter_accuracy(const Eigen::MatrixXd& jacobian, const Eigen::VectorXd& residuals,
                                     const std::vector<std::string>& names, const Eigen::VectorXd& values,
                                     const AccuracyOptions& options) {
  options.validate();
  const Eigen::Index m = jacobian.cols();
  if (residuals.size() != jacobian.rows() || static_cast<Eigen::Index>(names.size()) != m ||
      values.size() != m) {
    throw InputError(fmt::format("parameter accuracy: a {} x {} Jacobian with {} residuals, {} names, {} values",
                                 jacobian.rows(), m, residuals.size(), names.size(), values.size()));
  }
  ParameterAccuracy out;
  for (Eigen::Index i = 0; i < jacobian.rows(); ++i) {
    if (residuals[i] != 0.0 || jacobian.row(i).squaredNorm() > 0.0) ++out.residuals;
  }
  const int dof = out.residuals - static_cast<int>(m);
  out.residual_variance = dof > 0 ? residuals.squaredNorm() / dof : kInf;
  if (dof <= 0) {
    out.notes.push_back(fmt::format("{} residuals for {} parameters: no residual variance, no bounds",
                                    out.residuals, m));
  }
  const double s2 = out.residual_variance;

  // G = S^T S scaled to a unit diagonal, so that the eigenvalue test does
  // not depend on the parameters' units.
  const Eigen::MatrixXd g = jacobian.transpose() * jacobian;
  Eigen::VectorXd scale = Eigen::VectorXd::Zero(m);
  std::vector<bool> determined(m, true);
  for (Eigen::Index i = 0; i < m; ++i) {
    if (g(i, i) > 0.0) {
      scale[i] = 1.0 / std::sqrt(g(i, i));
    } else {
      determined[i] = false;
    }
  }
  Eigen::MatrixXd g_inverse = Eigen::MatrixXd::Zero(m, m);  // of the scaled G
  if (m > 0) {
    const Eigen::MatrixXd scaled = scale.asDiagonal() * g * scale.asDiagonal();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(scaled);
    const Eigen::VectorXd& lambda = eigen.eigenvalues();
    const Eigen::MatrixXd& v = eigen.eigenvectors();
    const double largest = lambda.maxCoeff();
    for (Eigen::Index k = 0; k < m; ++k) {
      if (lambda[k] > kNullEigenvalue * largest) {
        g_inverse += v.col(k) * v.col(k).transpose() / lambda[k];
      } else {
        for (Eigen::Index i = 0; i < m; ++i) {
          if (std::abs(v(i, k)) > kNullComponent) determined[i] = false;
        }
      }
    }
  }
  out.covariance.setZero(m, m);
  out.correlation.setZero(m, m);
  std::vector<std::string> undetermined;
  for (Eigen::Index i = 0; i < m; ++i) {
    ParameterAccuracyEntry e;
    e.name = names[i];
    e.value = values[i];
    for (Eigen::Index j = 0; j < m; ++j) {
      if (determined[i] && determined[j]) {
        const double c = s2 == 0.0 ? 0.0 : s2 * scale[i] * scale[j] * g_inverse(i, j);
        out.covariance(i, j) = c;
        out.correlation(i, j) = g_inverse(i, j) / std::sqrt(g_inverse(i, i) * g_inverse(j, j));
      } else {
        out.covariance(i, j) = kInf;
        out.correlation(i, j) = std::numeric_limits<double>::quiet_NaN();
      }
    }
    e.cramer_rao = determined[i] ? std::sqrt(out.covariance(i, i)) : kInf;
    e.insensitivity = g(i, i) > 0.0 ? (s2 == 0.0 ? 0.0 : std::sqrt(s2) * scale[i]) : kInf;
    e.cramer_rao_percent = percent(e.cramer_rao, e.value);
    e.insensitivity_percent = percent(e.insensitivity, e.value);
    e.meets_guides = e.cramer_rao <= options.cramer_rao_guide * std::abs(e.value) &&
                     e.insensitivity <= options.insensitivity_guide * std::abs(e.value);
    if (!determined[i]) undetermined.push_back(e.name);
    out.parameters.push_back(e);
  }
  if (!undetermined.empty()) {
    out.notes.push_back(fmt::format("the data do not determine {} (the information matrix is singular "
                                    "along them): fix or drop some",
                                    fmt::join(undetermined, ", ")));
  }
  for (Eigen::Index i = 0; i < m; ++i) {
    for (Eigen::Index j = i + 1; j < m; ++j) {
      const double r = out.correlation(i, j);
      if (std::isfinite(r) && std::abs(r) >= options.correlation_threshold) {
        out.correlated.push_back({names[i], names[j], r});
      }
    }
  }
  std::stable_sort(out.correlated.begin(), out.correlated.end(),
                   [](const CorrelatedPair& a, const CorrelatedPair& b) {
                     return std::abs(a.correlation) > std::abs(b.correlation);
                   });
  return out;
}

}  // namespace aerotune
