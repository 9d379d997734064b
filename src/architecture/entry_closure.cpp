#include "architecture/entry_closure.hpp"

#include <fmt/format.h>

#include "aerotune/core/error.hpp"

namespace aerotune::frequency_detail {

EntryClosure::EntryClosure(const ControllerProgram& program)
    : program_(program),
      w_rows_(static_cast<Eigen::Index>(program.measured.size()), program.nu),
      w_stamp_(program.measured.size(), 0),
      x_column_stamp_(static_cast<std::size_t>(program.nv), 0) {
  x_columns_.reserve(static_cast<std::size_t>(program.nv));
}

void EntryClosure::select(const std::vector<std::pair<int, int>>& entries) {
  const ControllerProgram& pr = program_;
  const int num_outputs = static_cast<int>(pr.measured.size());
  for (const auto& e : entries) {
    if (e.first < 0 || e.first >= num_outputs || e.second < 0 || e.second >= pr.nv) {
      throw InputError(fmt::format("frequency response: entry ({}, {}) outside {} x {}", e.first,
                                   e.second, num_outputs, pr.nv));
    }
  }
  ++calls_;
  x_columns_.clear();
  for (const auto& e : entries) {
    const int s = pr.measured[e.first];
    const bool needs_x = pr.measured_input[e.first] >= 0 || pr.sees_plant(s);
    if (needs_x && x_column_stamp_[e.second] != calls_) {
      x_column_stamp_[e.second] = calls_;
      x_columns_.push_back(e.second);
    }
  }
}

}  // namespace aerotune::frequency_detail
