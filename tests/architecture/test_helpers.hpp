// Shared fixtures for the architecture tests.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/architecture/cascaded_inner_loop.hpp"
#include "aerotune/blocks/factory.hpp"
#include "aerotune/io/model_file.hpp"

namespace aerotune::testing {

inline std::string source_path(const std::string& relative) {
  return std::string(AEROTUNE_SOURCE_DIR) + "/" + relative;
}

inline std::unique_ptr<Block> plant_block(const StateSpace& model, double ts,
                                          const std::string& name = "plant") {
  BlockSpec spec;
  spec.type = "plant";
  spec.name = name;
  spec.sample_time = ts;
  spec.model = model;
  return make_block(spec);
}

// The reference axis table (../shared/reference/tuning-problem.md).
inline CascadedInnerLoopSpec reference_table() {
  CascadedInnerLoopSpec spec;
  spec.sample_time = 0.01;
  const auto axis = [](const char* name, const char* actuator, double sign, const char* angle,
                       const char* rate, double wn_hz, std::optional<NotchSettings> notch) {
    CascadedAxis a;
    a.name = name;
    a.actuator = actuator;
    a.sign = sign;
    a.angle = angle;
    a.rate = rate;
    a.wn_hz = wn_hz;
    a.notch = notch;
    return a;
  };
  spec.axes = {axis("roll", "dlat", 1.0, "phi", "p", 1.3, NotchSettings{11.880, 0.2241, 30.0, 1.0}),
               axis("pitch", "dlon", -1.0, "theta", "q", 1.3, NotchSettings{8.366, 0.2032, 30.0, 1.0}),
               axis("yaw", "dped", 1.0, "psi", "r", 1.5, std::nullopt),
               axis("heave", "dcol", 1.0, "", "hdot", 0.8, std::nullopt)};
  return spec;
}

// The reference architecture around the three shipped R-50 models.
inline Architecture reference_architecture() {
  std::vector<std::unique_ptr<Block>> plants;
  std::vector<std::string> names;
  for (const char* file : {"models/r50-hover.yaml", "models/r50-hover-soft-rotor.yaml",
                           "models/r50-hover-stiff-rotor.yaml"}) {
    const Model model = load_model_file(source_path(file));
    plants.push_back(plant_block(model.system, 0.01));
    names.push_back(model.name);
  }
  return Architecture(expand_cascaded_inner_loop(reference_table()), std::move(plants), names);
}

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
