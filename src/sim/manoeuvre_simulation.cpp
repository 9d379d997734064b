#include "aerotune/sim/manoeuvre_simulation.hpp"

#include "aerotune/core/suggest.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "aerotune/blocks/plant.hpp"
#include "aerotune/core/error.hpp"

namespace aerotune {

double manoeuvre_end_time(const Manoeuvre& m) {
  switch (m.kind) {
    case ManoeuvreKind::kStep:
      return m.start;
    case ManoeuvreKind::kDoublet:
      return m.start + 2.0 * m.pulse_width;
    case ManoeuvreKind::k3211:
      return m.start + 7.0 * m.pulse_width;
    case ManoeuvreKind::kTable:
      return m.table.empty() ? 0.0 : m.table.back().first;
  }
  return 0.0;
}

const BlockInstance* command_filter_block(const Diagram& d, const AxisSpec& loop) {
  if (loop.command_filter.empty()) return nullptr;
  for (const auto& b : d.blocks) {
    if (b.block->name() == loop.command_filter) return &b;
  }
  return nullptr;
}

std::vector<std::string> reference_signals(const Diagram& d) {
  std::vector<std::string> out;
  const auto add = [&](const std::string& s) {
    if (!s.empty() && std::find(out.begin(), out.end(), s) == out.end()) out.push_back(s);
  };
  for (const auto& loop : d.axes) {
    if (const BlockInstance* cf = command_filter_block(d, loop)) {
      for (const auto& s : cf->output_signals) add(s);
    } else {
      add(loop.reference);
    }
  }
  return out;
}

ManoeuvreRun simulate_manoeuvre(const Architecture& arch, int model, const std::string& axis,
                                const Manoeuvre& manoeuvre,
                                const ManoeuvreSimulationOptions& options) {
  manoeuvre.validate();
  if (!(options.settle_time_s >= 0.0) || !std::isfinite(options.settle_time_s)) {
    throw InputError(fmt::format("manoeuvre simulation: settle_time_s must be >= 0 s, got {}",
                                 options.settle_time_s));
  }
  if (model < 0 || model >= arch.num_models()) {
    throw InputError(fmt::format("model index {} out of range (architecture has {} models)", model,
                                 arch.num_models()));
  }
  const Diagram& d = arch.diagram();
  HybridSimulationOptions sim = options.simulation;
  if (sim.duration == 0.0) sim.duration = manoeuvre_end_time(manoeuvre) + options.settle_time_s;
  sim.validate();

  ManoeuvreRun run;
  const std::vector<std::string> refs = reference_signals(d);
  run.reference_count = static_cast<int>(refs.size());
  std::vector<std::string> record = refs;
  const auto* plant = dynamic_cast<const PlantBlock*>(&arch.plant(model));
  const std::vector<std::string> outputs =
      plant == nullptr ? std::vector<std::string>{} : channel_names(plant->model().outputs());
  for (const auto& loop : d.axes) {
    if (std::find(outputs.begin(), outputs.end(), loop.controlled) == outputs.end() &&
        std::find(record.begin(), record.end(), loop.controlled) == record.end()) {
      record.push_back(loop.controlled);
    }
  }
  for (const auto& s : sim.record_signals) {
    if (std::find(record.begin(), record.end(), s) == record.end()) record.push_back(s);
  }
  sim.record_signals = record;

  const int samples = static_cast<int>(std::floor(sim.duration / d.sample_time + 1e-9)) + 1;
  Eigen::MatrixXd exo = manoeuvre_inputs(d, axis, manoeuvre, samples);
  for (const auto& [name, values] : options.added_inputs) {
    const auto at = std::find(d.inputs.begin(), d.inputs.end(), name);
    if (at == d.inputs.end()) {
      throw InputError(fmt::format("added input '{}' is not an input of the diagram{}", name,
                                   did_you_mean(name, d.inputs)));
    }
    const Eigen::Index c = at - d.inputs.begin();
    for (Eigen::Index k = 0; k < samples && k < static_cast<Eigen::Index>(values.size()); ++k) {
      exo(k, c) += values[static_cast<std::size_t>(k)];
    }
  }
  run.result = simulate_hybrid(arch, model, exo, sim);
  run.metrics = simulation_metrics(arch, run.result, axis, options.metrics);
  return run;
}

SimulationMetrics step_simulation_metrics(const Architecture& arch, int model,
                                          const std::string& axis, double step_size,
                                          double duration_s) {
  if (!(duration_s > 0.0) || !std::isfinite(duration_s)) {
    throw InputError(
        fmt::format("step simulation: duration must be > 0 s and finite, got {}", duration_s));
  }
  Manoeuvre step;
  step.kind = ManoeuvreKind::kStep;
  step.amplitude = step_size;
  step.start = 0.0;
  ManoeuvreSimulationOptions options;
  options.simulation.points_per_sample = 1;
  options.simulation.duration = duration_s;
  return simulate_manoeuvre(arch, model, axis, step, options).metrics;
}

}  // namespace aerotune
