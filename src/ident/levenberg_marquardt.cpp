#include "levenberg_marquardt.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <cmath>
#include <utility>

#include "aerotune/core/error.hpp"

namespace aerotune {

namespace {

class CallbackCost final : public ceres::CostFunction {
 public:
  CallbackCost(const LeastSquaresProblem& problem, int unknowns) : problem_(problem), unknowns_(unknowns) {
    set_num_residuals(problem.num_residuals);
    mutable_parameter_block_sizes()->push_back(unknowns);
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(parameters[0], unknowns_);
    const bool want = jacobians != nullptr && jacobians[0] != nullptr;
    // A trial point where the model cannot be evaluated (a time constant
    // through 0 in a divisor) is a rejected step; no exception crosses Ceres.
    try {
      if (!problem_.evaluate(x, r_, want ? &jacobian_ : nullptr)) return false;
    } catch (const Error&) {
      return false;
    }
    if (!r_.allFinite() || (want && !jacobian_.allFinite())) return false;
    Eigen::Map<Eigen::VectorXd>(residuals, num_residuals()) = r_;
    if (want) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          jacobians[0], num_residuals(), unknowns_) = jacobian_;
    }
    return true;
  }

 private:
  const LeastSquaresProblem& problem_;
  int unknowns_;
  mutable Eigen::VectorXd r_;
  mutable Eigen::MatrixXd jacobian_;
};

}  // namespace

void LevenbergMarquardtOptions::validate() const {
  if (max_iterations < 1) throw InputError(fmt::format("max_iterations: {} is below 1", max_iterations));
  const std::pair<const char*, double> tolerances[] = {{"function_tolerance", function_tolerance},
                                                       {"gradient_tolerance", gradient_tolerance},
                                                       {"parameter_tolerance", parameter_tolerance}};
  for (const auto& [name, t] : tolerances) {
    if (!(t >= 0.0) || !std::isfinite(t)) throw InputError(fmt::format("{}: {} is not a number >= 0", name, t));
  }
}

FitSummary solve_least_squares(const LeastSquaresProblem& problem, Eigen::VectorXd& x,
                               const LevenbergMarquardtOptions& settings) {
  settings.validate();
  FitSummary summary;
  Eigen::VectorXd r;
  if (!problem.evaluate(x, r, nullptr) || !r.allFinite()) {
    throw NumericalError("the fit's residuals cannot be evaluated at the start values");
  }
  summary.initial_cost = summary.final_cost = r.squaredNorm();
  if (x.size() == 0) {
    summary.termination = FitTermination::kNothingToFit;
    summary.message = fmt::format("no free parameter: cost {:.6g}", summary.final_cost);
    return summary;
  }

  CallbackCost cost(problem, static_cast<int>(x.size()));
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem ceres_problem(problem_options);
  ceres_problem.AddResidualBlock(&cost, nullptr, x.data());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    if (std::isfinite(problem.lower[i])) ceres_problem.SetParameterLowerBound(x.data(), static_cast<int>(i), problem.lower[i]);
    if (std::isfinite(problem.upper[i])) ceres_problem.SetParameterUpperBound(x.data(), static_cast<int>(i), problem.upper[i]);
  }

  ceres::Solver::Options options;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = settings.max_iterations;
  options.function_tolerance = settings.function_tolerance;
  options.gradient_tolerance = settings.gradient_tolerance;
  options.parameter_tolerance = settings.parameter_tolerance;
  options.num_threads = 1;  // one residual block: nothing to share, and the same bits every run
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;

  ceres::Solver::Summary report;
  ceres::Solve(options, &ceres_problem, &report);
  if (report.termination_type == ceres::FAILURE || report.termination_type == ceres::USER_FAILURE) {
    throw NumericalError(fmt::format("the fit failed: {}", report.message));
  }
  if (!problem.evaluate(x, r, nullptr) || !r.allFinite()) {
    throw NumericalError("the fit's residuals cannot be evaluated at its solution");
  }
  summary.final_cost = r.squaredNorm();
  summary.iterations = static_cast<int>(report.iterations.size()) - 1;  // the first entry is the start
  summary.seconds = report.total_time_in_seconds;
  summary.termination =
      report.termination_type == ceres::CONVERGENCE ? FitTermination::kConverged : FitTermination::kMaxIterations;
  summary.message = fmt::format("{} after {} iterations: cost {:.6g} -> {:.6g} ({})", to_string(summary.termination),
                                summary.iterations, summary.initial_cost, summary.final_cost, report.message);
  return summary;
}

}  // namespace aerotune
