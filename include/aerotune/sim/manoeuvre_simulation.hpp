// A manoeuvre flown in the hybrid simulation and measured: the exogenous
// inputs built from the manoeuvre on one axis, every loop's references
// (command-filter outputs) recorded, and the run's metrics. `aerotune
// simulate` prints this; the sweep calls step_simulation_metrics() for the
// actuator use and t90 of its large step.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/sim/hybrid_simulation.hpp"
#include "aerotune/sim/manoeuvre.hpp"
#include "aerotune/sim/simulation_metrics.hpp"

namespace aerotune {

struct ManoeuvreSimulationOptions {
  // The simulation. duration 0 here means manoeuvre_end_time() +
  // settle_time_s; record_signals are added to (see reference_signals()).
  HybridSimulationOptions simulation;
  // Simulated time after the manoeuvre's last edge when simulation.duration
  // is 0 (s), >= 0.
  double settle_time_s = 5.0;
  SimulationMetricsOptions metrics;
  // Further diagram inputs driven during the run (e.g. the excitation
  // signals of an identification flight, see actuator_excitation.hpp): a
  // name from diagram.inputs and its value at each controller sample from
  // t = 0, zero after the last, added to what the manoeuvre puts there. An
  // unknown name is an InputError with did-you-mean.
  std::vector<std::pair<std::string, std::vector<double>>> added_inputs;
};

struct ManoeuvreRun {
  HybridSimulationResult result;
  SimulationMetrics metrics;
  // Columns of result.signals that are references (command-filter outputs),
  // in order: the first reference_count entries of result.signal_names.
  int reference_count = 0;
};

// The time (s) of the manoeuvre's last edge: start for a step, start + 2T
// for a doublet, start + 7T for 3-2-1-1, the last table time for a table.
double manoeuvre_end_time(const Manoeuvre& manoeuvre);

// The command-filter block of `loop` (AxisSpec::command_filter), or null
// when the loop names none or the diagram has no block of that name.
const BlockInstance* command_filter_block(const Diagram& diagram, const AxisSpec& loop);

// Every loop's reference signals, diagram order: the outputs of its command
// filter block (reference and rate reference), else its `reference` signal.
std::vector<std::string> reference_signals(const Diagram& diagram);

// Flies `manoeuvre` on loop `axis` of model `model` from rest (every other
// input zero). Records the references and every loop's controlled variable
// that is not a plant output. Throws InputError for an unknown axis or model
// and bad options, NumericalError when the integration fails.
ManoeuvreRun simulate_manoeuvre(const Architecture& architecture, int model,
                                const std::string& axis, const Manoeuvre& manoeuvre,
                                const ManoeuvreSimulationOptions& options = {});

// For the sweep: a step of `step_size` (command units: rad for an angle
// axis) at t = 0 on `axis` of model `model`, simulated for `duration_s` with
// samples only as output rows (points_per_sample = 1). The metrics hold
// peak_actuator (fraction of the range half-width, largest actuator) and
// step.metrics.t90_s (s, +inf when 90 % is never reached).
SimulationMetrics step_simulation_metrics(const Architecture& architecture, int model,
                                          const std::string& axis, double step_size,
                                          double duration_s = 5.0);

}  // namespace aerotune
