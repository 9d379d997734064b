// A fit model identified in the source's order of work
// (docs/identification.md, sec. 4.5):
//   1. the free parameters not marked for the time stage fitted to the
//      measured frequency responses (frequency_fit.hpp), the others held;
//   2. with records, the free time-stage parameters fitted to them by
//      output error (output_error_fit.hpp), the rest held at stage 1's
//      values; with records but none marked, only the per-record offsets
//      (the verification);
//   3. every record simulated with the final values: the time-domain match.
// Then one table of every parameter's value and accuracy, each from the
// stage that fitted it.
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "aerotune/ident/fit_model.hpp"
#include "aerotune/ident/frequency_fit.hpp"
#include "aerotune/ident/output_error_fit.hpp"
#include "aerotune/lti/parametric_state_space.hpp"
#include "aerotune/lti/pade_delay.hpp"

namespace aerotune {

struct IdentificationOptions {
  FrequencyFitOptions frequency;
  OutputErrorOptions time;
};

struct IdentifiedParameter {
  std::string name;
  double value = 0.0;
  bool free = false;
  bool time_stage = false;
  bool fitted = false;  // moved by a stage (a time-stage parameter without records is not)
  // One standard deviation (s), from the stage that fitted it: +inf when
  // the data do not determine it; NaN when it was not fitted.
  double cramer_rao = std::numeric_limits<double>::quiet_NaN();
  double insensitivity = std::numeric_limits<double>::quiet_NaN();
  bool meets_guides = false;
};

struct IdentificationResult {
  Eigen::VectorXd values;  // every parameter
  std::vector<IdentifiedParameter> parameters;  // model order
  FrequencyFitResult frequency;
  std::optional<OutputErrorResult> time;  // with records
  std::vector<CorrelatedPair> correlated;  // from both stages (not the offsets), by decreasing |r|
  std::vector<std::string> notes;
};

// `records` may be null or empty (no time stage). Throws as the stages do.
IdentificationResult identify_model(const FitModel& model, const std::vector<MeasuredResponse>& data,
                                    const TimeRecords* records, const IdentificationOptions& options = {});

// The identified parametric model: `structure` at the identified values,
// each fitted parameter with a normal uncertainty of sd its Cramér-Rao
// bound (when finite; the others keep theirs), and each delay of `delays`
// whose identified value is positive as its Padé approximant (a delay
// identified as 0 is dropped, with a note added to `notes`).
ParametricStateSpace identified_parametric_model(const ParametricStateSpace& structure,
                                                 const IdentificationResult& result,
                                                 const std::vector<InputDelay>& delays,
                                                 std::vector<std::string>* notes = nullptr);

}  // namespace aerotune
