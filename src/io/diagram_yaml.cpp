// `aerotune spec expand`: a diagram written back as the explicit
// `architecture:` section, loadable in place of the template.
#include <fmt/format.h>

#include <sstream>

#include "aerotune/blocks/sum.hpp"
#include "aerotune/io/spec_file.hpp"

namespace aerotune {

namespace {

std::string number(double v) { return fmt::format("{}", v); }

std::string list(const std::vector<std::string>& items) {
  return fmt::format("[{}]", fmt::join(items, ", "));
}

}  // namespace

std::string diagram_to_yaml(const Diagram& d) {
  std::ostringstream os;
  os << "architecture:\n";
  os << "  sample_time: " << number(d.sample_time) << "\n";
  os << "  inputs: " << list(d.inputs) << "\n";
  os << "  plant: {inputs: " << list(d.plant_inputs) << ", outputs: " << list(d.plant_outputs) << "}\n";
  os << "  analysis_points: " << list(d.analysis_points) << "\n";
  os << "  blocks:\n";
  for (const auto& inst : d.blocks) {
    const Block& b = *inst.block;
    os << "    - name: " << b.name() << "\n";
    os << "      type: " << b.type() << "\n";
    if (!inst.axis.empty()) os << "      axis: " << inst.axis << "\n";
    const OptionValues options = b.option_values();
    if (!options.empty()) {
      os << "      options: {";
      for (std::size_t i = 0; i < options.size(); ++i) {
        os << (i ? ", " : "") << options[i].first << ": " << options[i].second;
      }
      os << "}\n";
    }
    if (const auto* sum = dynamic_cast<const SumBlock*>(&b)) {
      std::vector<std::string> signed_inputs;
      for (std::size_t i = 0; i < inst.input_signals.size(); ++i) {
        signed_inputs.push_back((sum->signs()[i] < 0 ? "-" : "+") + inst.input_signals[i]);
      }
      os << "      inputs: " << list(signed_inputs) << "\n";
    } else {
      os << "      inputs: {";
      for (std::size_t i = 0; i < inst.input_signals.size(); ++i) {
        os << (i ? ", " : "") << b.inputs()[i].name << ": " << inst.input_signals[i];
      }
      os << "}\n";
    }
    os << "      outputs: {";
    bool first = true;
    for (std::size_t j = 0; j < inst.output_signals.size(); ++j) {
      if (inst.output_signals[j].empty()) continue;
      os << (first ? "" : ", ") << b.outputs()[j].name << ": " << inst.output_signals[j];
      first = false;
    }
    os << "}\n";
    if (!b.parameters().empty()) {
      os << "      parameters:\n";
      for (const Parameter& p : b.parameters()) {
        os << "        " << p.name << ": {value: " << number(p.value);
        if (p.tunable) {
          os << ", tunable: true, lower: " << number(p.lower) << ", upper: " << number(p.upper);
        }
        os << "}";
        if (!p.unit.empty()) os << "  # " << p.unit;
        os << "\n";
      }
    }
  }
  if (!d.axes.empty()) {
    os << "  axes:\n";
    for (const auto& l : d.axes) {
      os << "    - {name: " << l.name << ", command: " << l.command << ", controlled: " << l.controlled
         << ", reference: " << l.reference << ", actuator: " << l.actuator
         << ", feedforward_input: " << l.feedforward_input
         << ", feedforward_output: " << l.feedforward_output << ", sign: " << number(l.sign)
         << ", command_filter: " << l.command_filter << "}\n";
    }
  }
  return os.str();
}

}  // namespace aerotune
