#include "aerotune/export/c_literal.hpp"

#include <fmt/format.h>
#include <fmt/printf.h>

#include <cmath>
#include <limits>

#include "aerotune/core/error.hpp"

namespace aerotune {

const char* c_type_name(CPrecision precision) {
  return precision == CPrecision::kFloat ? "float" : "double";
}

std::string c_literal(double value, CPrecision precision, const std::string& what) {
  if (!std::isfinite(value)) {
    throw InputError(fmt::format("{} = {} is not finite; C has no literal for it", what, value));
  }
  std::string text;
  if (precision == CPrecision::kFloat) {
    if (std::abs(value) > static_cast<double>(std::numeric_limits<float>::max())) {
      throw InputError(fmt::format("{} = {} is beyond the float range; export with --double", what,
                                   value));
    }
    // 9 significant digits identify every float (FLT_DECIMAL_DIG).
    text = fmt::sprintf("%.9g", static_cast<double>(static_cast<float>(value)));
  } else {
    text = fmt::sprintf("%.17g", value);  // DBL_DECIMAL_DIG: reads back exactly
  }
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  if (precision == CPrecision::kFloat) text += "f";
  return text;
}

}  // namespace aerotune
