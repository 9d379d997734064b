// A SISO transfer function num(s)/den(s) (or of z for ts > 0) as a state-
// space realisation (controllable canonical form), coefficients in
// descending powers. Throws InputError for an improper function (deg num >
// deg den), a zero leading denominator coefficient or a non-finite one.
#pragma once

#include <vector>

#include "aerotune/lti/state_space.hpp"

namespace aerotune {

StateSpace transfer_function(const std::vector<double>& num, const std::vector<double>& den,
                             double sample_time = 0.0);

}  // namespace aerotune
