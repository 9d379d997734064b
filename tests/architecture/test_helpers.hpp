// The architecture tests' request shapes on the reference loop
// (support/reference_problem.hpp).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "support/reference_problem.hpp"

namespace aerotune::testing {

// Frequency-response channels of the reference loop with outputs of every
// kind: plant outputs, plant inputs (X itself), inner controller signals that
// see the plant, and feedforward signals that see only their command
// (R_my = 0: no closure); inputs at the commands and at analysis points.
inline const std::vector<std::string>& mixed_inputs() {
  static const std::vector<std::string> inputs = {"roll.cmd", "pitch.cmd", "yaw.cmd", "heave.cmd",
                                                  "dlat",     "dlon",      "phi",     "hdot"};
  return inputs;
}
inline const std::vector<std::string>& mixed_outputs() {
  static const std::vector<std::string> outputs = {
      "phi", "q", "dlat", "dcol", "roll.u_ff", "pitch.u_ff", "yaw.e_rate", "heave.u_ff"};
  return outputs;
}

// Entry requests on mixed_inputs() x mixed_outputs() of each shape: every
// entry; a few scattered ones (most columns of X unused, one repeated); only
// feedforward outputs (no column of X at all).
inline std::vector<std::vector<std::pair<int, int>>> mixed_entry_requests() {
  std::vector<std::vector<std::pair<int, int>>> requests(3);
  const int no = static_cast<int>(mixed_outputs().size());
  const int ni = static_cast<int>(mixed_inputs().size());
  for (int o = 0; o < no; ++o) {
    for (int i = 0; i < ni; ++i) requests[0].emplace_back(o, i);
  }
  requests[1] = {{0, 0}, {5, 1}, {2, 4}, {3, 3}, {7, 3}, {6, 2}, {0, 0}, {4, 6}};
  requests[2] = {{4, 0}, {5, 1}, {7, 3}, {4, 1}};
  return requests;
}

}  // namespace aerotune::testing
