// Did-you-mean for block, parameter and port names; private to src/blocks.
// Parameter names differ by case only (kP/kD/kI), so a case-insensitive
// match is the best guess before edit distance, which would tie "kd" between
// kP and kD.
#pragma once

#include <cctype>
#include <string>
#include <vector>

#include "aerotune/core/suggest.hpp"

namespace aerotune::blocks_detail {

inline std::string suggestion(const std::string& name, const std::vector<std::string>& candidates) {
  auto lower = [](std::string s) {
    for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  for (const auto& c : candidates) {
    if (lower(c) == lower(name)) return " (did you mean '" + c + "'?)";
  }
  return did_you_mean(name, candidates);
}

}  // namespace aerotune::blocks_detail
