#include "aerotune/sim/simulation_metrics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "aerotune/blocks/saturation.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"

namespace aerotune {

namespace {

void check_rows(const Eigen::Ref<const Eigen::VectorXd>& t, Eigen::Index rows, const char* what) {
  if (rows != t.size()) {
    throw InputError(
        fmt::format("simulation metrics: {} has {} rows for {} times", what, rows, t.size()));
  }
}

// Column `name` of `names`, or -1.
int find_column(const std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

// A variable of the run: a plant output, else a recorded signal.
Eigen::VectorXd variable(const HybridSimulationResult& r, const std::string& name,
                         const std::string& axis) {
  if (const int c = find_column(r.output_names, name); c >= 0) return r.outputs.col(c);
  if (const int c = find_column(r.signal_names, name); c >= 0) return r.signals.col(c);
  throw InputError(fmt::format(
      "simulation metrics: axis '{}': '{}' is neither a plant output nor a recorded signal of "
      "the run",
      axis, name));
}

}  // namespace

FirstStepMetrics first_step_metrics(const Eigen::Ref<const Eigen::VectorXd>& t,
                                    const Eigen::Ref<const Eigen::VectorXd>& command,
                                    const Eigen::Ref<const Eigen::VectorXd>& response,
                                    const SimulationMetricsOptions& options) {
  check_rows(t, command.size(), "the command");
  check_rows(t, response.size(), "the response");
  if (!(options.settling_band_fraction > 0.0) || !std::isfinite(options.settling_band_fraction)) {
    throw InputError(fmt::format("simulation metrics: settling_band_fraction must be > 0, got {}",
                                 options.settling_band_fraction));
  }
  FirstStepMetrics s;
  const Eigen::Index n = t.size();
  Eigen::Index k0 = 0;
  while (k0 < n && command[k0] == (k0 == 0 ? 0.0 : command[k0 - 1])) ++k0;
  if (k0 == n) return s;
  Eigen::Index k1 = k0 + 1;
  while (k1 < n && command[k1] == command[k0]) ++k1;
  if (k1 - k0 < 2) return s;  // held for one row only: no level to measure against
  const Eigen::Index last = std::min(k1, n - 1);  // the row of the next change is in the window
  s.found = true;
  s.time_s = t[k0];
  s.end_s = t[last];
  s.from = k0 == 0 ? 0.0 : command[k0 - 1];
  s.to = command[k0];
  StepMetricsOptions o;
  o.initial_value = s.from;
  o.settling_band_fraction = options.settling_band_fraction;
  const Eigen::VectorXd t_rel = t.segment(k0, last - k0 + 1).array() - s.time_s;
  s.metrics = step_metrics(t_rel, response.segment(k0, last - k0 + 1), s.to, o);
  return s;
}

ActuatorUse actuator_use(const Eigen::Ref<const Eigen::VectorXd>& t,
                         const Eigen::Ref<const Eigen::VectorXd>& applied,
                         const Eigen::Ref<const Eigen::VectorXd>& command, double lower,
                         double upper) {
  check_rows(t, applied.size(), "the applied actuator");
  check_rows(t, command.size(), "the actuator command");
  if (!(lower < upper) || !std::isfinite(lower) || !std::isfinite(upper)) {
    throw InputError(
        fmt::format("simulation metrics: actuator range [{}, {}] must be finite with lower < upper",
                    lower, upper));
  }
  ActuatorUse u;
  if (t.size() == 0) return u;
  const double centre = 0.5 * (upper + lower);
  const double half = 0.5 * (upper - lower);
  Eigen::Index peak = 0;
  u.peak_fraction = (applied.array() - centre).abs().maxCoeff(&peak) / half;
  u.peak_time_s = t[peak];
  u.peak_command_fraction = (command.array() - centre).abs().maxCoeff() / half;
  for (Eigen::Index i = 0; i + 1 < t.size(); ++i) {
    if (command[i] > upper || command[i] < lower) u.time_saturated_s += t[i + 1] - t[i];
  }
  return u;
}

SimulationMetrics simulation_metrics(const Architecture& arch, const HybridSimulationResult& r,
                                     const std::string& axis,
                                     const SimulationMetricsOptions& options) {
  const Diagram& d = arch.diagram();
  std::vector<std::string> axes;
  const AxisSpec* loop = nullptr;
  for (const auto& l : d.axes) {
    axes.push_back(l.name);
    if (l.name == axis) loop = &l;
  }
  if (loop == nullptr) {
    throw InputError(
        fmt::format("simulation metrics: unknown axis '{}'{}", axis, did_you_mean(axis, axes)));
  }
  SimulationMetrics m;
  m.axis = axis;
  m.command = loop->command;
  m.controlled = loop->controlled;
  const int cmd = find_column(r.exogenous_names, loop->command);
  if (cmd < 0) {
    throw InputError(fmt::format(
        "simulation metrics: axis '{}': command '{}' is not an exogenous input of the run", axis,
        loop->command));
  }
  m.step =
      first_step_metrics(r.t, r.exogenous.col(cmd), variable(r, loop->controlled, axis), options);

  for (std::size_t j = 0; j < r.actuator_names.size(); ++j) {
    ActuatorMetrics a;
    a.name = r.actuator_names[j];
    for (const auto& b : d.blocks) {
      const auto* sat = dynamic_cast<const SaturationBlock*>(b.block.get());
      if (sat == nullptr || b.output_signals.empty() || b.output_signals[0] != a.name) continue;
      const int c = find_column(r.command_names, b.input_signals[0]);
      if (c < 0) continue;
      a.command = b.input_signals[0];
      a.lower = sat->lower();
      a.upper = sat->upper();
      a.use = actuator_use(r.t, r.actuators.col(static_cast<Eigen::Index>(j)), r.commands.col(c),
                           a.lower, a.upper);
      break;
    }
    m.actuators.push_back(a);
  }
  for (std::size_t j = 0; j < m.actuators.size(); ++j) {
    const ActuatorUse& u = m.actuators[j].use;
    if (std::isnan(u.peak_fraction)) continue;
    const ActuatorUse* best =
        m.largest_actuator < 0 ? nullptr : &m.actuators[m.largest_actuator].use;
    if (best == nullptr || u.peak_fraction > best->peak_fraction ||
        (u.peak_fraction == best->peak_fraction &&
         u.peak_command_fraction > best->peak_command_fraction)) {
      m.largest_actuator = static_cast<int>(j);
    }
  }
  if (m.largest_actuator >= 0) m.peak_actuator = m.actuators[m.largest_actuator].use.peak_fraction;

  for (const auto& l : d.axes) {
    if (l.name == axis) continue;
    CouplingMetrics c;
    c.axis = l.name;
    c.controlled = l.controlled;
    const Eigen::VectorXd y = variable(r, l.controlled, l.name);
    if (y.size() > 0) {
      Eigen::Index peak = 0;
      c.peak = (y.array() - y[0]).abs().maxCoeff(&peak);
      c.peak_time_s = r.t[peak];
    }
    m.coupling.push_back(c);
  }
  return m;
}

}  // namespace aerotune
