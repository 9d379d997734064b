// Error types shared by every layer. Only src/cli turns them into exit codes
// and messages on the terminal.
#pragma once

#include <stdexcept>
#include <string>

namespace aerotune {

// What kind of failure an error reports (src/cli maps each to an exit code).
enum class ErrorKind {
  kInput,      // bad user input (a file, a spec, a flag)
  kNumerical,  // a computation could not be carried out (a singular loop, ...)
  kInternal,   // a broken invariant inside the engine
  kOutput,     // a result could not be written (a full disk, a closed pipe)
};

const char* to_string(ErrorKind kind);

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const { return kind_; }

 private:
  ErrorKind kind_;
};

// Bad input. Messages follow "file:line: key.path: what is wrong" where known.
class InputError : public Error {
 public:
  explicit InputError(const std::string& message) : Error(ErrorKind::kInput, message) {}
};

class NumericalError : public Error {
 public:
  explicit NumericalError(const std::string& message) : Error(ErrorKind::kNumerical, message) {}
};

class OutputError : public Error {
 public:
  explicit OutputError(const std::string& message) : Error(ErrorKind::kOutput, message) {}
};

}  // namespace aerotune
