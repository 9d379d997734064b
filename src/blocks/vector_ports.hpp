// Numbered port and parameter names of the MIMO blocks: in1..inN, and
// matrix entries named <M><row>_<col> from 1. Private to src/blocks.
#pragma once

#include <fmt/format.h>

#include <string>

#include "aerotune/blocks/block.hpp"

namespace aerotune::blocks_detail {

inline Channels numbered_ports(const std::string& base, int count) {
  Channels c;
  for (int i = 1; i <= count; ++i) c.push_back({base + std::to_string(i), ""});
  return c;
}

inline std::string entry_name(const std::string& matrix, int row, int col) {
  return fmt::format("{}{}_{}", matrix, row + 1, col + 1);
}

}  // namespace aerotune::blocks_detail
