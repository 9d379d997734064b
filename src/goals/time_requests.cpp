#include "goals/time_requests.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "aerotune/core/error.hpp"
#include "goals/intern.hpp"

namespace aerotune::goals_detail {

int TimeRequests::add(const std::vector<std::string>& inputs,
                      const std::vector<std::string>& outputs, int steps) {
  if (steps < 1) {
    throw InputError(fmt::format("time-domain request: horizon must be >= 1 sample (got {})", steps));
  }
  for (const auto& s : inputs) architecture_.signal_index(s);  // InputError for unknown names
  for (const auto& s : outputs) architecture_.signal_index(s);
  Request t;
  bool added = false;
  for (const auto& s : inputs) t.inputs.push_back(intern(union_inputs_, s, added));
  for (const auto& s : outputs) t.outputs.push_back(intern(union_outputs_, s, added));
  if (steps > steps_) {
    steps_ = steps;
    added = true;
  }
  if (added) changed_ = true;
  for (std::size_t h = 0; h < requests_.size(); ++h) {
    if (requests_[h].inputs == t.inputs && requests_[h].outputs == t.outputs) {
      return static_cast<int>(h);
    }
  }
  // A new request can pair known signals anew: the simulations' output
  // sets change (on first use only; a goal asks the same each evaluation).
  changed_ = true;
  requests_.push_back(std::move(t));
  return static_cast<int>(requests_.size()) - 1;
}

bool TimeRequests::take_change() {
  if (!changed_) return false;
  input_rows_.assign(union_inputs_.size(), {});
  for (const Request& t : requests_) {
    for (int i : t.inputs) {
      input_rows_[i].insert(input_rows_[i].end(), t.outputs.begin(), t.outputs.end());
    }
  }
  for (auto& rows : input_rows_) {
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
  }
  changed_ = false;
  return true;
}

}  // namespace aerotune::goals_detail
