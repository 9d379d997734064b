// The time-domain signals the goals ask for: the union of every request's
// inputs and outputs, between which one closed loop per model is built,
// and the longest horizon. A step on a union input simulates only the
// outputs some request pairs with that input.
#pragma once

#include <string>
#include <vector>

#include "aerotune/architecture/architecture.hpp"

namespace aerotune::goals_detail {

class TimeRequests {
 public:
  explicit TimeRequests(const Architecture& architecture) : architecture_(architecture) {}

  // Registers a request (InputError for unknown signal names, a horizon
  // below one sample); the same request again gets the same handle.
  int add(const std::vector<std::string>& inputs, const std::vector<std::string>& outputs,
          int steps);
  int size() const { return static_cast<int>(requests_.size()); }
  // Union indices of a request's signals.
  const std::vector<int>& inputs(int handle) const { return requests_.at(handle).inputs; }
  const std::vector<int>& outputs(int handle) const { return requests_.at(handle).outputs; }

  const std::vector<std::string>& union_inputs() const { return union_inputs_; }
  const std::vector<std::string>& union_outputs() const { return union_outputs_; }
  int steps() const { return steps_; }
  // The union outputs some request pairs with union input `input`,
  // ascending (valid after take_change()).
  const std::vector<int>& rows_of(int input) const { return input_rows_[input]; }
  // True once after the union changed (new signals, new pairs or a longer
  // horizon): what was built on the old union must be built again.
  bool take_change();

 private:
  struct Request {
    std::vector<int> inputs, outputs;  // union indices
  };
  const Architecture& architecture_;
  std::vector<Request> requests_;
  std::vector<std::vector<int>> input_rows_;
  std::vector<std::string> union_inputs_, union_outputs_;
  int steps_ = 0;
  bool changed_ = true;
};

}  // namespace aerotune::goals_detail
