// Checks that a concrete block was given its own parameter list (same names,
// same order as its defaults); private to src/blocks.
#pragma once

#include <fmt/format.h>

#include <string>
#include <utility>
#include <vector>

#include "aerotune/blocks/block.hpp"
#include "aerotune/core/error.hpp"

namespace aerotune::blocks_detail {

inline std::vector<Parameter> checked_parameters(std::vector<Parameter> given,
                                                 const std::vector<Parameter>& defaults,
                                                 const char* type) {
  bool same = given.size() == defaults.size();
  for (std::size_t i = 0; same && i < given.size(); ++i) same = given[i].name == defaults[i].name;
  if (!same) {
    throw Error(ErrorKind::kInternal,
                fmt::format("{} block constructed with a parameter list that does not match its "
                            "defaults",
                            type));
  }
  return given;
}

}  // namespace aerotune::blocks_detail
