// A parametric model (lti/parametric_state_space.hpp, a parametric model
// file) as the model an identification fit adjusts (fit_model.hpp): its
// parameters with their values as the start, `free` and bounds as
// declared, and the exact derivatives of its expressions (product and
// quotient rules) as the matrices' derivatives, so that the fit's
// frequency-response Jacobian is exact.
#pragma once

#include <vector>

#include "aerotune/ident/fit_model.hpp"
#include "aerotune/lti/parametric_state_space.hpp"

namespace aerotune {

// `input_delays`: per input, the index of the parameter that is its pure
// delay, or -1; empty for none (FitModel::input_delays). The model is
// copied: the result does not refer to `model`.
FitModel parametric_fit_model(const ParametricStateSpace& model, std::vector<int> input_delays = {});

}  // namespace aerotune
