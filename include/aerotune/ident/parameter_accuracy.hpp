// How well a least-squares fit determines its parameters (docs/identification.md,
// sec. 4.3), from the residuals r (the fit minimises sum r^2) and their
// Jacobian S = dr/dp over the m estimated parameters at the solution:
//
//   s^2 = sum r^2 / (N - m)       the residual variance, N residuals that take part
//   F   = S^T S / s^2             Fisher information (the cost's Gauss-Newton
//                                 Hessian is H = 2 S^T S, so F = H / (2 s^2))
//   CR_i = sqrt((F^-1)_ii)        Cramer-Rao bound (one standard deviation)
//   I_i  = 1 / sqrt(F_ii)         insensitivity: the bound were every other
//                                 parameter known
//   r_ij = (F^-1)_ij / (CR_i CR_j) correlation
//
// A large CR with a small insensitivity means a parameter correlated with
// others; a large insensitivity, one the cost hardly depends on.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

namespace aerotune {

struct AccuracyOptions {
  // Pairs with |r_ij| >= correlation_threshold are reported as correlated.
  double correlation_threshold = 0.9;
  // The usual guides (Tischler & Remple), as fractions of |value|: a
  // parameter is well determined when CR <= cramer_rao_guide |value| and
  // I <= insensitivity_guide |value|.
  double cramer_rao_guide = 0.20;
  double insensitivity_guide = 0.10;

  void validate() const;  // InputError naming the first bad field
};

struct ParameterAccuracyEntry {
  std::string name;
  double value = 0.0;
  double cramer_rao = 0.0;     // +inf when the data do not determine it
  double insensitivity = 0.0;  // +inf when the cost does not depend on it
  double cramer_rao_percent = 0.0;     // 100 CR / |value| (+inf at value 0)
  double insensitivity_percent = 0.0;  // 100 I / |value|
  bool meets_guides = false;  // both within the guides
};

struct CorrelatedPair {
  std::string first, second;
  double correlation = 0.0;
};

struct ParameterAccuracy {
  std::vector<ParameterAccuracyEntry> parameters;  // in the order given
  Eigen::MatrixXd covariance;   // F^-1 (+inf rows and columns for the undetermined)
  Eigen::MatrixXd correlation;  // NaN where undetermined
  std::vector<CorrelatedPair> correlated;  // by decreasing |r|
  double residual_variance = 0.0;          // s^2
  int residuals = 0;                       // N
  std::vector<std::string> notes;          // e.g. which parameters the data do not determine
};

// `jacobian` N x m, `residuals` N, one name and value per column. Rows
// that are zero in both (zero weight) do not count in N.
ParameterAccuracy parameter_accuracy(const Eigen::MatrixXd& jacobian, const Eigen::VectorXd& residuals,
                                     const std::vector<std::string>& names, const Eigen::VectorXd& values,
                                     const AccuracyOptions& options = {});

}  // namespace aerotune
