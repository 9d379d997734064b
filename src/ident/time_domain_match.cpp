#include "aerotune/ident/time_domain_match.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "aerotune/core/error.hpp"

namespace aerotune {

namespace {

void check_lengths(const Eigen::VectorXd& measured, const Eigen::VectorXd& simulated) {
  if (measured.size() != simulated.size() || measured.size() == 0) {
    throw InputError(fmt::format("time-domain match: {} measured and {} simulated samples", measured.size(),
                                 simulated.size()));
  }
}

OutputMatch match(const std::string& name, const Eigen::VectorXd& y, const Eigen::VectorXd& y_hat) {
  return {name, theil_inequality_coefficient(y, y_hat), rms_error(y, y_hat)};
}

}  // namespace

double rms_error(const Eigen::VectorXd& measured, const Eigen::VectorXd& simulated) {
  check_lengths(measured, simulated);
  return std::sqrt((measured - simulated).squaredNorm() / static_cast<double>(measured.size()));
}

double theil_inequality_coefficient(const Eigen::VectorXd& measured, const Eigen::VectorXd& simulated) {
  const double n = static_cast<double>(measured.size());
  const double rms = rms_error(measured, simulated);
  const double scale = std::sqrt(measured.squaredNorm() / n) + std::sqrt(simulated.squaredNorm() / n);
  return scale > 0.0 ? rms / scale : std::numeric_limits<double>::quiet_NaN();
}

TimeDomainMatch time_domain_match(const std::vector<std::string>& outputs, const std::vector<Eigen::MatrixXd>& measured,
                                  const std::vector<Eigen::MatrixXd>& simulated) {
  if (measured.size() != simulated.size() || measured.empty()) {
    throw InputError(fmt::format("time-domain match: {} measured and {} simulated records", measured.size(),
                                 simulated.size()));
  }
  const auto ny = static_cast<Eigen::Index>(outputs.size());
  Eigen::Index total = 0;
  for (std::size_t r = 0; r < measured.size(); ++r) {
    if (measured[r].cols() != ny || simulated[r].cols() != ny || measured[r].rows() != simulated[r].rows()) {
      throw InputError(fmt::format("time-domain match: record {} is {} x {} measured, {} x {} simulated, for {} outputs",
                                   r + 1, measured[r].rows(), measured[r].cols(), simulated[r].rows(),
                                   simulated[r].cols(), ny));
    }
    total += measured[r].rows();
  }
  TimeDomainMatch out;
  for (std::size_t r = 0; r < measured.size(); ++r) {
    std::vector<OutputMatch> per_output;
    for (Eigen::Index o = 0; o < ny; ++o) per_output.push_back(match(outputs[o], measured[r].col(o), simulated[r].col(o)));
    out.records.push_back(per_output);
  }
  for (Eigen::Index o = 0; o < ny; ++o) {
    Eigen::VectorXd y(total), y_hat(total);
    Eigen::Index at = 0;
    for (std::size_t r = 0; r < measured.size(); ++r) {
      const Eigen::Index n = measured[r].rows();
      y.segment(at, n) = measured[r].col(o);
      y_hat.segment(at, n) = simulated[r].col(o);
      at += n;
    }
    out.outputs.push_back(match(outputs[o], y, y_hat));
  }
  return out;
}

}  // namespace aerotune
