#include "aerotune/ident/frequency_fit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "aerotune/core/error.hpp"
#include "levenberg_marquardt.hpp"

namespace aerotune {

void FrequencyFitOptions::validate() const {
  weights.validate();
  accuracy.validate();
  solver.validate();
}

FrequencyFitResult fit_frequency_responses(const FitModel& model, const std::vector<MeasuredResponse>& data,
                                           const FrequencyFitOptions& options) {
  options.validate();
  model.validate();
  CiferCost cost(model, data, options.weights);
  const std::vector<int> free = cost.free_parameters();
  Eigen::VectorXd values = model.values();

  LeastSquaresProblem problem;
  problem.num_residuals = cost.num_residuals();
  const auto n = static_cast<Eigen::Index>(free.size());
  problem.lower.resize(n);
  problem.upper.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const FitParameter& p = model.parameters[free[i]];
    problem.lower[i] = p.lower;
    problem.upper[i] = p.upper;
    for (int k : model.input_delays) {
      if (k == free[i]) problem.lower[i] = std::max(problem.lower[i], 0.0);  // a delay stays causal
    }
  }
  Eigen::VectorXd full = values;
  problem.evaluate = [&](const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd* jacobian) {
    for (Eigen::Index i = 0; i < n; ++i) full[free[i]] = x[i];
    return cost.evaluate(full, r, jacobian);
  };
  Eigen::VectorXd x(n);
  for (Eigen::Index i = 0; i < n; ++i) x[i] = values[free[i]];
  Eigen::VectorXd r;
  if (!cost.evaluate(values, r, nullptr)) {
    throw NumericalError("fit: the model's frequency response is zero or unbounded at a fitted frequency "
                         "at the start values");
  }

  FrequencyFitResult result;
  result.summary = solve_least_squares(problem, x, options.solver);
  for (Eigen::Index i = 0; i < n; ++i) values[free[i]] = x[i];
  result.values = values;

  Eigen::MatrixXd jacobian;
  if (!cost.evaluate(values, r, &jacobian)) {
    throw NumericalError("fit: the model's frequency response cannot be evaluated at the solution");
  }
  const std::vector<double> costs = cost.pair_costs(r);
  for (std::size_t p = 0; p < costs.size(); ++p) {
    const CiferPair& pair = cost.pairs()[p];
    result.costs.push_back({pair.input, pair.output, pair.points, costs[p]});
    result.average_cost += costs[p];
  }
  result.average_cost /= static_cast<double>(costs.size());
  std::vector<std::string> names;
  Eigen::VectorXd free_values(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    names.push_back(model.parameters[free[i]].name);
    free_values[i] = values[free[i]];
  }
  result.accuracy = parameter_accuracy(jacobian, r, names, free_values, options.accuracy);
  result.free_parameters = free;
  return result;
}

}  // namespace aerotune
