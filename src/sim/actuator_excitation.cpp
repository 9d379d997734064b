#include "aerotune/sim/actuator_excitation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <memory>

#include "aerotune/blocks/factory.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"

namespace aerotune {

Architecture with_actuator_excitations(
    const Architecture& arch, const std::vector<std::pair<std::string, std::string>>& injections) {
  Diagram d = arch.diagram();
  for (const auto& [actuator, name] : injections) {
    if (std::find(d.plant_inputs.begin(), d.plant_inputs.end(), actuator) == d.plant_inputs.end()) {
      throw InputError(fmt::format("excitation: '{}' is not an actuator (plant input){}", actuator,
                                   did_you_mean(actuator, d.plant_inputs)));
    }
    bool taken = std::find(d.inputs.begin(), d.inputs.end(), name) != d.inputs.end();
    for (const BlockInstance& b : d.blocks)
      taken = taken || std::count(b.output_signals.begin(), b.output_signals.end(), name) > 0;
    taken = taken || std::count(d.plant_outputs.begin(), d.plant_outputs.end(), name) > 0;
    if (taken) throw InputError(fmt::format("excitation: '{}' is already a signal of the diagram", name));

    // The block driving the actuator.
    BlockInstance* driver = nullptr;
    for (BlockInstance& b : d.blocks) {
      if (std::count(b.output_signals.begin(), b.output_signals.end(), actuator) > 0) driver = &b;
    }
    BlockSpec sum;
    sum.type = "sum";
    sum.name = name + ".sum";
    sum.sample_time = d.sample_time;
    sum.signs = {1.0, 1.0};
    if (driver != nullptr && driver->block->type() == "saturation") {
      // Before the saturation: command + excitation -> saturation.
      const std::string command = driver->input_signals.at(0);
      const std::string excited = command + "+" + name;
      driver->input_signals[0] = excited;
      d.blocks.push_back({make_block(sum), {command, name}, {excited}, ""});
    } else {
      // After whatever drives it (or an exogenous actuator signal).
      const std::string raw = actuator + "-" + name;
      if (driver != nullptr) {
        std::replace(driver->output_signals.begin(), driver->output_signals.end(), actuator, raw);
      } else {
        std::replace(d.inputs.begin(), d.inputs.end(), actuator, raw);
      }
      d.blocks.push_back({make_block(sum), {raw, name}, {actuator}, ""});
    }
    d.inputs.push_back(name);
  }
  std::vector<std::unique_ptr<Block>> plants;
  std::vector<std::string> names;
  for (int m = 0; m < arch.num_models(); ++m) {
    plants.push_back(arch.plant(m).clone());
    names.push_back(arch.model_name(m));
  }
  // The sums have no parameters and come last: the parameter order holds.
  Architecture out(std::move(d), std::move(plants), std::move(names));
  out.set_parameter_values(arch.parameter_values());
  return out;
}

}  // namespace aerotune
