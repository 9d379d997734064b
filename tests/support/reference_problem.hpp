// The reference problem for every test that needs it, in one place: the
// spec (specs/r50-inner-loop.yaml, docs/reference/tuning-problem.md), its
// axis table written out independently of the spec parser, the reference
// architecture around the three shipped R-50 models, and the fixed gain
// sets the tests fly it with. Helpers live in aerotune::testing.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/architecture/cascaded_inner_loop.hpp"
#include "aerotune/blocks/factory.hpp"
#include "aerotune/io/model_file.hpp"
#include "aerotune/problem/tuning_spec.hpp"

namespace aerotune::testing {

// A path in the source tree.
inline std::string source_path(const std::string& relative) {
  return std::string(AEROTUNE_SOURCE_DIR) + "/" + relative;
}

inline const std::vector<std::string>& reference_model_files() {
  static const std::vector<std::string> files = {
      "models/r50-hover.yaml", "models/r50-hover-soft-rotor.yaml",
      "models/r50-hover-stiff-rotor.yaml"};
  return files;
}

// The reference spec, read once.
inline const TuningSpec& reference_spec() {
  static const TuningSpec spec = load_tuning_spec(source_path("specs/r50-inner-loop.yaml"));
  return spec;
}

// A discrete plant block of `model` at sample time ts.
inline std::unique_ptr<Block> plant_block(const StateSpace& model, double ts,
                                          const std::string& name = "plant") {
  BlockSpec spec;
  spec.type = "plant";
  spec.name = name;
  spec.sample_time = ts;
  spec.model = model;
  return make_block(spec);
}

// The reference axis table as docs/reference/tuning-problem.md gives it,
// with the template's default parameters (every gain 0).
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

// reference_table() around the three R-50 models (discretised by ZOH at the
// controller rate, as the plant block does).
inline Architecture reference_architecture() {
  std::vector<std::unique_ptr<Block>> plants;
  std::vector<std::string> names;
  for (const std::string& file : reference_model_files()) {
    const Model model = load_model_file(source_path(file));
    plants.push_back(plant_block(model.system, 0.01));
    names.push_back(model.name);
  }
  return Architecture(expand_cascaded_inner_loop(reference_table()), std::move(plants), names);
}

inline void set_parameters(Architecture& arch,
                           const std::vector<std::pair<const char*, double>>& values) {
  for (const auto& [name, v] : values) arch.set_parameter(arch.parameter_index(name), v);
}

// Moderate PID gains on every axis: stable on every model, well inside the
// actuator range for small commands; no feedforward.
inline Architecture reference_with_moderate_gains() {
  Architecture arch = reference_architecture();
  set_parameters(arch, {{"roll.kP", 0.35}, {"roll.kI", 0.2},  {"roll.kD", 0.06},  {"roll.c", 0.02},
                        {"pitch.kP", 0.5}, {"pitch.kI", 0.3}, {"pitch.kD", 0.1},  {"yaw.kP", 0.6},
                        {"yaw.kI", 0.2},   {"yaw.kD", 0.1},   {"heave.kP", 0.05}, {"heave.kI", 0.02}});
  return arch;
}

// Every tunable parameter set, feedforward included, and a narrower
// lateral-cyclic range, so that a roll manoeuvre saturates.
inline const std::vector<std::pair<const char*, double>>& feedforward_gains() {
  static const std::vector<std::pair<const char*, double>> gains = {
      {"roll.kP", 0.35},   {"roll.kI", 0.2},    {"roll.kD", 0.06},   {"roll.a", 0.3},
      {"roll.b", 0.6},     {"roll.c", 0.1},     {"pitch.kP", 0.5},   {"pitch.kI", 0.3},
      {"pitch.kD", 0.1},   {"pitch.a", 0.2},    {"pitch.b", 0.5},    {"pitch.c", 0.1},
      {"yaw.kP", 0.6},     {"yaw.kI", 0.2},     {"yaw.kD", 0.1},     {"yaw.a", -0.1},
      {"yaw.b", 0.4},      {"yaw.c", 0.05},     {"heave.kP", 0.05},  {"heave.kI", 0.02},
      {"heave.a", 0.5},    {"heave.b", 0.7},    {"heave.c", 0.02},
      {"roll.sat.lower", -0.25}, {"roll.sat.upper", 0.25}};
  return gains;
}

inline Architecture reference_with_feedforward_gains() {
  Architecture arch = reference_architecture();
  set_parameters(arch, feedforward_gains());
  return arch;
}

}  // namespace aerotune::testing
