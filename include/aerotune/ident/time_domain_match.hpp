// How well simulated outputs match measured ones (docs/identification.md,
// sec. 4.4), per output:
//
//   rms = sqrt(mean((y - y_hat)^2))                         (the output's unit)
//   TIC = rms / (sqrt(mean(y^2)) + sqrt(mean(y_hat^2)))     Theil's inequality
//         coefficient: 0 a perfect match, 1 the worst (y_hat = -y or 0);
//         guide TIC <= 0.25-0.3 (Tischler & Remple)
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

namespace aerotune {

// NaN when both are identically zero (nothing to compare); InputError for
// different or zero lengths.
double theil_inequality_coefficient(const Eigen::VectorXd& measured, const Eigen::VectorXd& simulated);
double rms_error(const Eigen::VectorXd& measured, const Eigen::VectorXd& simulated);

struct OutputMatch {
  std::string output;
  double tic = 0.0;
  double rms = 0.0;
};

struct TimeDomainMatch {
  std::vector<OutputMatch> outputs;               // every record's samples together
  std::vector<std::vector<OutputMatch>> records;  // per record
};

// measured[r] and simulated[r]: samples x outputs of record r.
TimeDomainMatch time_domain_match(const std::vector<std::string>& outputs, const std::vector<Eigen::MatrixXd>& measured,
                                  const std::vector<Eigen::MatrixXd>& simulated);

}  // namespace aerotune
