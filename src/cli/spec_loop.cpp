// Spec + gains + axis -> one closed loop (src/cli/spec_loop.hpp).
#include "cli/spec_loop.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <optional>

#include "aerotune/core/error.hpp"
#include "aerotune/io/gains_file.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "aerotune/core/suggest.hpp"
#include "aerotune/uncertainty/recorded_models.hpp"
#include "cli/output.hpp"

namespace aerotune::cli {

std::string SpecLoop::description() const {
  return fmt::format("spec {}, model {}, axis {} ({} -> {}){}", spec_name, model_name, axis,
                     command, controlled, start_values ? ", start values" : "");
}

const AxisSpec& find_axis(const Diagram& diagram, const std::string& axis) {
  std::vector<std::string> axes;
  for (const AxisSpec& l : diagram.axes) {
    if (l.name == axis) return l;
    axes.push_back(l.name);
  }
  if (axis.empty()) {
    throw InputError(
        fmt::format("--axis is required with a tuning spec (axes: {})", fmt::join(axes, ", ")));
  }
  throw InputError(fmt::format("--axis '{}': the spec has no such axis{} (axes: {})", axis,
                               did_you_mean(axis, axes), fmt::join(axes, ", ")));
}

int find_model(const Architecture& architecture, const std::string& name) {
  if (name.empty()) return 0;
  std::vector<std::string> names;
  for (int m = 0; m < architecture.num_models(); ++m) {
    if (architecture.model_name(m) == name) return m;
    names.push_back(architecture.model_name(m));
  }
  throw InputError(fmt::format("--model '{}': the spec has no such model{} (models: {})", name,
                               did_you_mean(name, names), fmt::join(names, ", ")));
}

SpecLoop load_spec_loop(const SpecLoopRequest& request) {
  TuningSpec spec = load_tuning_spec(request.spec);
  Architecture arch = build_architecture(spec);
  // The axis is checked before the gains file is read: a typo fails fast.
  // A copy: apply_gains may replace the architecture's internals.
  const AxisSpec loop = find_axis(arch.diagram(), request.axis);
  std::optional<GainsFile> gains;
  if (!request.gains.empty()) {
    gains = load_gains_file(request.gains);
    // A worst-case design's loop on any model it was tuned on (--model NAME-worst-K).
    if (!gains->worst_case_models.empty()) {
      spec = with_recorded_models(spec, *gains, request.gains);
      arch = build_architecture(spec);
    }
  }
  const int model = find_model(arch, request.model);
  std::vector<std::string> inputs = {loop.command};
  for (const std::string& name : request.extra_inputs) {
    try {
      arch.signal_index(name);
    } catch (const InputError& e) {
      throw InputError(fmt::format("{} {}: {}", request.extra_inputs_flag, name, e.what()));
    }
    inputs.push_back(name);
  }
  SpecLoop out;
  out.start_values = request.gains.empty();
  if (out.start_values) {
    fmt::print(stderr, "aerotune: no --gains given: using the spec's start values\n");
  } else {
    apply_gains(*gains, request.gains, arch);
  }
  out.spec_path = request.spec;
  out.gains_path = request.gains;
  out.spec_name = spec.name;
  out.model_name = arch.model_name(model);
  out.axis = loop.name;
  out.command = loop.command;
  out.controlled = loop.controlled;
  out.system = arch.closed_loop(model, inputs, {loop.controlled});
  return out;
}

bool is_tuning_spec_file(const std::string& path) {
  try {
    const YAML::Node root = YAML::LoadFile(path);
    if (!root.IsMap() || root["format"]) return false;  // model files say format:
    return static_cast<bool>(root["aerotune"]) || static_cast<bool>(root["models"]) ||
           static_cast<bool>(root["architecture"]);
  } catch (const YAML::Exception&) {
    return false;
  }
}

nlohmann::ordered_json spec_loop_json(const SpecLoop& l) {
  using Json = nlohmann::ordered_json;
  Json j = {{"model", l.model_name},
            {"spec", l.spec_path},
            {"gains", l.start_values ? Json(nullptr) : Json(l.gains_path)},
            {"axis", l.axis}};
  if (l.start_values) j["gains_note"] = "no gains file: the spec's start values";
  return j;
}

void require_sample_time(const SpecLoop& l, double dt) {
  const double ts = l.system.sample_time();
  if (std::abs(ts - dt) > 1e-9 * dt) {
    throw InputError(fmt::format("--dt {}: the loop of {} runs at the controller's sample time {} s",
                                 format_exact(dt), l.spec_path, format_exact(ts)));
  }
}

int channel_index(const StateSpace& sys, const std::string& flag, const std::string& name,
                  bool input, const std::string& file) {
  const int count = input ? sys.num_inputs() : sys.num_outputs();
  if (name.empty()) {
    if (count == 1) return 0;
    const auto names = channel_names(input ? sys.inputs() : sys.outputs());
    std::string list;
    for (std::size_t i = 0; i < names.size(); ++i) list += (i ? ", " : "") + names[i];
    throw InputError(fmt::format("{}: the model has {} {}s ({}): name one with {}", file, count,
                                 input ? "input" : "output", list, flag));
  }
  try {
    return input ? sys.input_index(name) : sys.output_index(name);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{} {}: {}", flag, name, e.what()));
  }
}

}  // namespace aerotune::cli
