#include "aerotune/core/error.hpp"

namespace aerotune {

const char* to_string(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::kInput:
      return "input error";
    case ErrorKind::kNumerical:
      return "numerical error";
    case ErrorKind::kInternal:
      return "internal error";
    case ErrorKind::kOutput:
      return "output error";
  }
  return "error";
}

}  // namespace aerotune
