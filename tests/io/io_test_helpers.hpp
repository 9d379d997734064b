// Shared by the io tests: paths in the source tree, whole-file reads, and
// the message of an expected InputError.
#pragma once

#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "aerotune/core/error.hpp"

namespace aerotune::testing {

inline std::string source(const std::string& rel) {
  return std::string(AEROTUNE_SOURCE_DIR) + "/" + rel;
}

inline std::string read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The InputError's message, or "(no error)".
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// `all` with its 1-based line `line` replaced by `text` (dropped when "").
inline std::string replace_line(const std::string& all, int line, const std::string& text) {
  std::string out;
  int n = 1;
  for (std::size_t start = 0; start < all.size(); ++n) {
    const std::size_t end = all.find('\n', start);
    out += n == line ? (text.empty() ? "" : text + "\n") : all.substr(start, end - start + 1);
    start = end + 1;
  }
  return out;
}

}  // namespace aerotune::testing
