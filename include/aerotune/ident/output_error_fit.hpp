// Output-error fit of some of a fit model's parameters to flight records
// (docs/identification.md, sec. 4.4): every record simulated with its
// recorded inputs (record_simulation.hpp), with a bias per input and a
// reference shift per measured output and record, and
//
//   J = 1/N sum_records sum_k sum_o w_o (y_hat_o[k] - y_o[k])^2,
//
// N the samples of every record together, minimised by Levenberg-Marquardt
// (Ceres) over the chosen parameters and the offsets, with the exact
// derivatives of the simulation (record_simulator.hpp); the other
// parameters held. With no parameter chosen it fits only the offsets: the
// time-domain verification of a frequency-domain fit. Then every record's
// match (time_domain_match.hpp).
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "aerotune/ident/fit_model.hpp"
#include "aerotune/ident/fit_summary.hpp"
#include "aerotune/ident/levenberg_marquardt_options.hpp"
#include "aerotune/ident/parameter_accuracy.hpp"
#include "aerotune/ident/record_simulation.hpp"
#include "aerotune/ident/time_domain_match.hpp"

namespace aerotune {

struct OutputErrorOptions {
  bool fit_input_bias = true;    // a constant per input and record
  bool fit_output_shift = true;  // a constant per measured output and record
  // w_o per measured output (1 / unit^2). Empty: 1 / the output's mean
  // square over every record (1 for an output identically zero), so that
  // outputs of different units weigh alike.
  std::vector<double> output_weights;
  AccuracyOptions accuracy;
  LevenbergMarquardtOptions solver;

  void validate() const;  // InputError naming the first bad field
};

struct OutputErrorResult {
  Eigen::VectorXd values;              // every parameter
  std::vector<int> fitted_parameters;  // model indices, as requested
  std::vector<RecordOffsets> offsets;  // per record (zeros where not fitted)
  std::vector<double> output_weights;  // w_o used
  double cost = 0.0;                   // J
  // Over the fitted parameters, then the offsets, named
  // "<record>:<input>.bias" and "<record>:<output>.shift".
  ParameterAccuracy accuracy;
  TimeDomainMatch match;               // every record with the fitted values and offsets
  std::vector<Eigen::MatrixXd> simulated;  // per record, samples x measured outputs
  FitSummary summary;
};

// Throws InputError for a bad model, records or options, a parameter
// index out of range, fixed or an input delay; NumericalError when a
// simulation diverges.
OutputErrorResult fit_output_error(const FitModel& model, const std::vector<int>& parameters, const TimeRecords& records,
                                   const OutputErrorOptions& options = {});

}  // namespace aerotune
