// The command line's exit codes: the one place that decides them.
//   0  success (a bad design, an unstable loop say, is reported, not an error)
//   1  the computation failed, or an internal error
//   2  bad input: a file, a spec, a flag
#pragma once

#include "aerotune/core/error.hpp"

namespace aerotune::cli {

inline constexpr int kExitSuccess = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;

inline int exit_code(ErrorKind kind) {
  return kind == ErrorKind::kInput ? kExitBadInput : kExitFailure;
}

}  // namespace aerotune::cli
