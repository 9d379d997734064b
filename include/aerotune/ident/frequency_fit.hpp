// A fit model's free parameters fitted to measured frequency responses
// (docs/identification.md, sec. 4): the CIFER cost (cifer_cost.hpp),
// averaged over the pairs, minimised by Levenberg-Marquardt (Ceres, with
// the exact Jacobian of model_frequency_response.hpp) inside the
// parameters' bounds; then the accuracy of every free parameter
// (parameter_accuracy.hpp).
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "aerotune/ident/cifer_cost.hpp"
#include "aerotune/ident/fit_model.hpp"
#include "aerotune/ident/fit_summary.hpp"
#include "aerotune/ident/levenberg_marquardt_options.hpp"
#include "aerotune/ident/parameter_accuracy.hpp"

namespace aerotune {

struct FrequencyFitOptions {
  CiferWeights weights;
  AccuracyOptions accuracy;
  LevenbergMarquardtOptions solver;

  void validate() const;  // InputError naming the first bad field
};

struct PairCost {
  std::string input, output;
  int points = 0;     // n_p
  double cost = 0.0;  // J_p
};

struct FrequencyFitResult {
  Eigen::VectorXd values;          // every parameter, the fixed ones as given
  std::vector<PairCost> costs;     // per pair, in the order given
  double average_cost = 0.0;       // J, the mean of the J_p
  ParameterAccuracy accuracy;      // over the free parameters, in model order
  std::vector<int> free_parameters;  // model indices of accuracy.parameters
  FitSummary summary;
};

// Fits from the parameters' values. Throws InputError for a bad model,
// data or options, NumericalError when the model's response cannot be
// evaluated at the start (a pole on the jw axis at a fitted frequency).
FrequencyFitResult fit_frequency_responses(const FitModel& model, const std::vector<MeasuredResponse>& data,
                                           const FrequencyFitOptions& options = {});

}  // namespace aerotune
