// The text of a parametric matrix entry (docs/model-format.md) read into a
// MatrixExpression:
//   expression = [sign] term {sign term},  sign = "+" | "-"
//   term       = factor {("*" | "/") factor}
//   factor     = number | parameter name
// e.g. `Ab/tau_f`, `-1/tau_f`, `2*Lb`, `Xu + 0.5*Xq`. Blanks are ignored.
#pragma once

#include <string>
#include <vector>

#include "aerotune/lti/parametric_state_space.hpp"

namespace aerotune::io_detail {

// Parses `text` against the declared `parameter_names`; on failure returns
// false and sets `error` ("unknown parameter 'Lbb' (did you mean 'Lb'?)",
// "expected a number or a parameter name at character 4 of 'Ab//tau_f'").
bool parse_matrix_expression(const std::string& text,
                             const std::vector<std::string>& parameter_names,
                             MatrixExpression* expression, std::string* error);

}  // namespace aerotune::io_detail
