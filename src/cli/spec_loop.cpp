// Spec + gains + axis -> one closed loop (src/cli/spec_loop.hpp).
#include "cli/spec_loop.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>

#include <cstdio>

#include "aerotune/core/error.hpp"
#include "aerotune/io/gains_file.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "aerotune/core/suggest.hpp"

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
  const TuningSpec spec = load_tuning_spec(request.spec);
  Architecture arch = build_architecture(spec);
  // Names are checked before the gains file is read: a typo fails fast.
  // A copy: apply_gains may replace the architecture's internals.
  const AxisSpec loop = find_axis(arch.diagram(), request.axis);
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
    apply_gains(load_gains_file(request.gains), request.gains, arch);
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

}  // namespace aerotune::cli
