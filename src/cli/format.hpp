// Formatting helpers shared by the subcommands.
#pragma once

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/text.hpp"

namespace aerotune::cli {

using Json = nlohmann::ordered_json;

// A finite number, or null: JSON has no infinity, and a made-up stand-in
// would be worse. Callers add a note saying why a value is null.
inline Json number_or_null(double value) {
  return std::isfinite(value) ? Json(value) : Json(nullptr);
}

}  // namespace aerotune::cli
