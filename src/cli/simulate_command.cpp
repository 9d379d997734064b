// aerotune simulate SPEC [--gains G] --manoeuvre step|doublet|3211|csv
//   --axis AXIS (--amplitude-deg A | --amplitude X | --csv-command FILE)
//   [--model NAME] [--step-s T] [--start-s S] [--duration S]
//   [--points-per-sample P] [--rate-limit R | NAME=R,...] [--rtol R] [--atol A]
//   [--excitation signals.csv] [-o run.csv] [--json]
// Flies a manoeuvre in the hybrid (CVODE + discrete controller) simulation
// and writes the run as CSV and/or its metrics as JSON. Everything is checked
// and simulated before the first byte is written, so bad input writes nothing.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "aerotune/core/constants.hpp"
#include "aerotune/blocks/plant.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/sim/actuator_excitation.hpp"
#include "aerotune/sim/continuous_plants.hpp"
#include "aerotune/sim/manoeuvre_simulation.hpp"
#include "aerotune/io/csv_table.hpp"
#include "aerotune/io/text_file.hpp"
#include "aerotune/io/gains_file.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "aerotune/core/suggest.hpp"
#include "aerotune/uncertainty/recorded_models.hpp"
#include "cli/commands.hpp"
#include "cli/format.hpp"
#include "cli/output.hpp"
#include "cli/spec_loop.hpp"

namespace aerotune::cli {

namespace {


struct SimulateArgs {
  std::string spec;
  std::string gains;
  std::string manoeuvre = "step";
  std::string axis;
  std::optional<double> amplitude_deg;
  std::optional<double> amplitude;
  double step_s = 1.0;
  double start_s = 1.0;
  std::string csv_command;
  std::string excitation;
  std::string model;
  double duration = 0.0;
  int points_per_sample = 10;
  double rtol = HybridSimulationOptions{}.rtol;
  double atol = HybridSimulationOptions{}.atol;
  std::vector<std::string> rate_limit;
  std::string output;
  bool json = false;
};

int index_of(const std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

ManoeuvreKind manoeuvre_kind(const std::string& name) {
  static const std::vector<std::pair<std::string, ManoeuvreKind>> kinds = {
      {"step", ManoeuvreKind::kStep},
      {"doublet", ManoeuvreKind::kDoublet},
      {"3211", ManoeuvreKind::k3211},
      {"csv", ManoeuvreKind::kTable}};
  std::vector<std::string> names;
  for (const auto& [n, k] : kinds) {
    if (n == name) return k;
    names.push_back(n);
  }
  throw InputError(fmt::format("--manoeuvre '{}': unknown manoeuvre{} (one of: {})", name,
                               did_you_mean(name, names), fmt::join(names, ", ")));
}

// Units of the signals the CSV shows, where the model or the loops say:
// plant channels from the model; a loop's command and reference in its
// controlled variable's unit, the command filter's rate output in that per s.
std::map<std::string, std::string> signal_units(const Architecture& arch, int model) {
  std::map<std::string, std::string> units;
  if (const auto* plant = dynamic_cast<const PlantBlock*>(&arch.plant(model))) {
    for (const auto& c : plant->model().outputs()) units[c.name] = c.unit;
    for (const auto& c : plant->model().inputs()) units[c.name] = c.unit;
  }
  const Diagram& d = arch.diagram();
  for (const auto& loop : d.axes) {
    const std::string u = units.count(loop.controlled) ? units[loop.controlled] : "";
    if (u.empty()) continue;
    units[loop.command] = u;
    units[loop.reference] = u;
    if (const BlockInstance* cf = command_filter_block(d, loop)) {
      if (!cf->output_signals.empty()) units[cf->output_signals[0]] = u;
      if (cf->output_signals.size() > 1 && !cf->output_signals[1].empty())
        units[cf->output_signals[1]] = u + "/s";
    }
  }
  return units;
}

std::string unit_of(const std::map<std::string, std::string>& units, const std::string& name) {
  const auto it = units.find(name);
  return it == units.end() ? std::string() : it->second;
}

// The manoeuvre from the flags; the amplitude in the command's units.
Manoeuvre manoeuvre_from_args(const SimulateArgs& a, const std::string& axis,
                              const std::string& unit) {
  Manoeuvre m;
  m.kind = manoeuvre_kind(a.manoeuvre);
  m.start = a.start_s;
  m.pulse_width = a.step_s;
  if (m.kind == ManoeuvreKind::kTable) {
    if (a.csv_command.empty()) throw InputError("--manoeuvre csv needs --csv-command FILE");
    if (a.amplitude_deg || a.amplitude) {
      throw InputError(fmt::format(
          "--amplitude-deg/--amplitude do not apply to --manoeuvre csv: the table gives the "
          "command itself, in the command's units ({})",
          unit.empty() ? "unknown" : unit));
    }
    m.table = read_command_table(a.csv_command);
    return m;
  }
  if (!a.csv_command.empty()) throw InputError("--csv-command is only used with --manoeuvre csv");
  if (a.amplitude_deg && a.amplitude) {
    throw InputError("give either --amplitude-deg or --amplitude, not both");
  }
  if (a.amplitude_deg) {
    if (unit != "rad" && unit != "deg") {
      throw InputError(fmt::format(
          "--amplitude-deg: axis '{}' does not control an angle (its unit is '{}'); give "
          "--amplitude in the command's own units",
          axis, unit.empty() ? "unknown" : unit));
    }
    m.amplitude = unit == "rad" ? *a.amplitude_deg * kDegToRad : *a.amplitude_deg;
  } else if (a.amplitude) {
    m.amplitude = *a.amplitude;
  } else if (!a.excitation.empty()) {
    m.amplitude = 0.0;  // an identification flight: the excitation alone
  } else {
    throw InputError(fmt::format(
        "--manoeuvre {} needs an amplitude: --amplitude-deg A (angle axes) or --amplitude X "
        "(command units, {})",
        a.manoeuvre, unit.empty() ? "unknown" : unit));
  }
  if (!std::isfinite(m.amplitude)) throw InputError("the amplitude must be finite");
  return m;
}

// --excitation FILE: the signals of `aerotune excite` (a time column `t`
// and one column per signal), each named after the actuator it is added to
// (`dlat`, or `dlat_sid` as a flight computer names its delta_SID). Each
// becomes the input <actuator>_sid of the flown diagram, added to the
// actuator's command before its saturation, sampled linearly at the
// controller's samples and zero outside the table.
struct ExcitationInputs {
  std::vector<std::pair<std::string, std::string>> injections;  // (actuator, input)
  std::vector<std::pair<std::string, std::vector<double>>> values;
  double end_s = 0.0;
};

ExcitationInputs read_excitation(const std::string& path, const Diagram& d) {
  ExcitationInputs out;
  if (path.empty()) return out;
  // Read once: the header decides the columns, the same text gives their values.
  const std::string text = read_text_file(path, "CSV file");
  const CsvTable head = parse_csv_table(text, path, {"t"}, "t");
  std::vector<std::string> names = {"t"};
  for (const CsvColumn& c : head.header) {
    if (c.name == "t") continue;
    const std::string actuator =
        c.name.size() > 4 && c.name.compare(c.name.size() - 4, 4, "_sid") == 0
            ? c.name.substr(0, c.name.size() - 4)
            : c.name;
    if (std::find(d.plant_inputs.begin(), d.plant_inputs.end(), actuator) == d.plant_inputs.end()) {
      throw InputError(fmt::format(
          "{}:{}: column '{}': no actuator '{}' to add it to{} (name a column after the "
          "actuator, e.g. dlat or dlat_sid)",
          path, head.header_line, c.name, actuator, did_you_mean(actuator, d.plant_inputs)));
    }
    for (const auto& [other, input] : out.injections) {
      if (other == actuator) {
        throw InputError(fmt::format("{}:{}: two columns excite actuator '{}'", path,
                                     head.header_line, actuator));
      }
    }
    out.injections.emplace_back(actuator, actuator + "_sid");
    names.push_back(c.name);
  }
  if (out.injections.empty()) {
    throw InputError(fmt::format("{}:{}: no signal columns beside 't'", path, head.header_line));
  }
  const CsvTable table = parse_csv_table(text, path, names, "t");
  const Eigen::VectorXd& t = table.columns[0];
  out.end_s = t(t.size() - 1);
  const int samples = static_cast<int>(std::floor(out.end_s / d.sample_time + 1e-9)) + 1;
  for (std::size_t s = 0; s < out.injections.size(); ++s) {
    const Eigen::VectorXd& v = table.columns[s + 1];
    std::vector<double> at_samples(static_cast<std::size_t>(samples), 0.0);
    Eigen::Index j = 0;
    for (int k = 0; k < samples; ++k) {
      const double tk = k * d.sample_time;
      if (tk < t(0)) continue;
      while (j + 1 < t.size() && t(j + 1) <= tk) ++j;
      at_samples[static_cast<std::size_t>(k)] =
          j + 1 < t.size() ? v(j) + (v(j + 1) - v(j)) * (tk - t(j)) / (t(j + 1) - t(j)) : v(j);
    }
    out.values.emplace_back(out.injections[s].second, std::move(at_samples));
  }
  return out;
}

// --rate-limit R (every actuator) or NAME=R,... (the others unlimited);
// plant-input units per second.
std::vector<double> rate_limits(const std::vector<std::string>& entries,
                                const std::vector<std::string>& actuators) {
  if (entries.empty()) return {};
  const auto parse = [](const std::string& text, const std::string& what) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != text.size() || !(v > 0.0)) {
      throw InputError(
          fmt::format("--rate-limit {}: '{}' is not a positive number (units/s)", what, text));
    }
    return v;
  };
  std::vector<double> limits(actuators.size(), std::numeric_limits<double>::infinity());
  if (entries.size() == 1 && entries[0].find('=') == std::string::npos) {
    std::fill(limits.begin(), limits.end(), parse(entries[0], "(every actuator)"));
    return limits;
  }
  for (const auto& e : entries) {
    const auto eq = e.find('=');
    if (eq == std::string::npos) {
      throw InputError(fmt::format(
          "--rate-limit '{}': expected NAME=R for each actuator (or one R for all)", e));
    }
    const std::string name = e.substr(0, eq);
    const int i = index_of(actuators, name);
    if (i < 0) {
      throw InputError(fmt::format("--rate-limit: no actuator '{}'{} (actuators: {})", name,
                                   did_you_mean(name, actuators), fmt::join(actuators, ", ")));
    }
    limits[i] = parse(e.substr(eq + 1), name);
  }
  return limits;
}

std::string column_name(const std::string& name, const std::string& unit) {
  return unit.empty() ? name : fmt::format("{}[{}]", name, unit);
}

// The run as CSV: a header naming every column (units in brackets where
// known), then one row per output time, every value exact.
std::string run_csv(const ManoeuvreRun& run, const std::map<std::string, std::string>& units) {
  const HybridSimulationResult& r = run.result;
  std::vector<std::string> header = {"t[s]"};
  std::vector<const Eigen::MatrixXd*> blocks;
  const auto add = [&](const Eigen::MatrixXd& m, const std::vector<std::string>& names,
                       const std::vector<std::string>& unit_names) {
    for (std::size_t c = 0; c < names.size(); ++c)
      header.push_back(column_name(names[c], unit_of(units, unit_names[c])));
    blocks.push_back(&m);
  };
  add(r.exogenous, r.exogenous_names, r.exogenous_names);
  add(r.signals, r.signal_names, r.signal_names);  // references first, then other recorded signals
  add(r.outputs, r.output_names, r.output_names);
  // Before saturation: in the units of the actuator the saturation drives.
  std::vector<std::string> command_units(r.command_names.size());
  for (const auto& a : run.metrics.actuators) {
    const int c = index_of(r.command_names, a.command);
    if (c >= 0) command_units[c] = a.name;
  }
  add(r.commands, r.command_names, command_units);
  add(r.actuators, r.actuator_names, r.actuator_names);
  add(r.integrators, r.integrator_names, r.integrator_names);

  std::string out = fmt::format("{}\n", fmt::join(header, ","));
  out.reserve(out.size() * static_cast<std::size_t>(r.t.size() + 1));
  for (Eigen::Index i = 0; i < r.t.size(); ++i) {
    out += format_exact(r.t(i));
    for (const Eigen::MatrixXd* m : blocks) {
      for (Eigen::Index c = 0; c < m->cols(); ++c) {
        out += ',';
        out += format_exact((*m)(i, c));
      }
    }
    out += '\n';
  }
  return out;
}

Json metrics_json(const SimulateArgs& a, const Architecture& arch, int model, const Manoeuvre& man,
                  const ManoeuvreRun& run, const std::map<std::string, std::string>& units) {
  const SimulationMetrics& m = run.metrics;
  const FirstStepMetrics& s = m.step;
  const std::string unit = unit_of(units, m.controlled);
  Json notes = Json::array();
  Json j;
  j["spec"] = a.spec;
  j["gains"] = a.gains.empty() ? Json(nullptr) : Json(a.gains);
  if (a.gains.empty()) notes.push_back("gains: none given; the spec's start values were used");
  j["model"] = arch.model_name(model);
  j["axis"] = m.axis;
  j["manoeuvre"] = a.manoeuvre;
  j["command"] = m.command;
  j["controlled"] = m.controlled;
  j["unit"] = unit;
  if (man.kind != ManoeuvreKind::kTable) j["amplitude"] = man.amplitude;
  const auto* plant = dynamic_cast<const PlantBlock*>(&arch.plant(model));
  j["plant"] = plant != nullptr && !plant->model().is_discrete()
                   ? "continuous (CVODE between samples)"
                   : "discrete (stepped at the samples)";
  j["sample_time_s"] = run.result.sample_time;
  j["points_per_sample"] = run.result.points_per_sample;
  j["duration_s"] = run.result.t.size() > 0 ? run.result.t(run.result.t.size() - 1) : 0.0;
  j["rows"] = run.result.t.size();
  j["diverged"] = run.result.diverged;
  j["diverged_at_s"] = number_or_null(run.result.diverged_at_s);
  if (run.result.diverged) {
    notes.push_back(fmt::format("{}; the run ends there, and every metric covers the record "
                                "before it",
                                run.result.divergence_note));
  }

  const double inf = std::numeric_limits<double>::infinity();
  const auto step_value = [&](double v) { return s.found ? number_or_null(v) : Json(nullptr); };
  j["first_step"] = {{"found", s.found},
                     {"time_s", step_value(s.time_s)},
                     {"end_s", step_value(s.end_s)},
                     {"from", s.found ? Json(s.from) : Json(nullptr)},
                     {"to", step_value(s.to)}};
  j["t90_s"] = step_value(s.metrics.t90_s);
  j["rise_time_s"] = step_value(s.metrics.rise_time_s);
  j["overshoot_pct"] = step_value(s.metrics.overshoot_pct);
  j["settling_time_s"] = step_value(s.metrics.settling_time_s);
  j["peak_value"] = step_value(s.metrics.peak_value);
  j["peak_time_s"] = step_value(s.metrics.peak_time_s);
  if (!s.found) {
    notes.push_back(
        "t90_s, rise_time_s, overshoot_pct, settling_time_s, peak_value, peak_time_s: the "
        "command has no step held for two output rows, so they are undefined (null)");
  } else {
    const std::string window =
        fmt::format("the first step's window, {} s to {} s", s.time_s, s.end_s);
    if (s.metrics.t90_s == inf)
      notes.push_back(fmt::format("t90_s: 90 % of the step is never reached in {}", window));
    if (s.metrics.rise_time_s == inf)
      notes.push_back(fmt::format("rise_time_s: 90 % of the step is never reached in {}", window));
    if (s.metrics.settling_time_s == inf) {
      notes.push_back(
          fmt::format("settling_time_s: not inside the 2 % band at the end of {}", window));
    }
  }

  Json actuators = Json::array();
  double longest_saturation = 0.0;
  for (const auto& act : m.actuators) {
    const bool known = !std::isnan(act.lower);
    if (!known) {
      notes.push_back(fmt::format(
          "actuator {}: no saturation block drives it, so its range and fractions are null",
          act.name));
    }
    longest_saturation = std::max(longest_saturation, act.use.time_saturated_s);
    actuators.push_back({{"name", act.name},
                         {"command", act.command.empty() ? Json(nullptr) : Json(act.command)},
                         {"unit", unit_of(units, act.name)},
                         {"lower", number_or_null(act.lower)},
                         {"upper", number_or_null(act.upper)},
                         {"peak_fraction", number_or_null(act.use.peak_fraction)},
                         {"peak_time_s", number_or_null(act.use.peak_time_s)},
                         {"peak_command_fraction", number_or_null(act.use.peak_command_fraction)},
                         {"time_saturated_s", act.use.time_saturated_s}});
  }
  j["peak_actuator"] = number_or_null(m.peak_actuator);
  j["largest_actuator"] =
      m.largest_actuator < 0 ? Json(nullptr) : Json(m.actuators[m.largest_actuator].name);
  j["time_saturated_s"] = longest_saturation;
  j["actuators"] = actuators;

  Json coupling = Json::array();
  for (const auto& c : m.coupling) {
    const std::string u = unit_of(units, c.controlled);
    Json e = {{"axis", c.axis},
              {"controlled", c.controlled},
              {"unit", u},
              {"peak", c.peak},
              {"peak_time_s", c.peak_time_s}};
    if (u == "rad") e["peak_deg"] = c.peak / kDegToRad;
    coupling.push_back(e);
  }
  j["cross_coupling"] = coupling;
  j["cvode_steps"] = run.result.cvode_steps;
  j["notes"] = notes;
  return j;
}

std::string metrics_text(const Architecture& arch, int model, const ManoeuvreRun& run,
                         const std::map<std::string, std::string>& units) {
  const SimulationMetrics& m = run.metrics;
  const StepMetrics& s = m.step.metrics;
  const std::string unit = unit_of(units, m.controlled);
  std::string out = fmt::format("{} on model {}: {} against {}\n", m.axis, arch.model_name(model),
                                m.controlled, m.command);
  if (run.result.diverged) {
    out += fmt::format("  DIVERGED: {}; the metrics below cover the record before it\n",
                       run.result.divergence_note);
  }
  if (m.step.found) {
    out += fmt::format("  first step {} -> {} {} at {} s (window to {} s)\n",
                       short_number(m.step.from), short_number(m.step.to), unit,
                       short_number(m.step.time_s), short_number(m.step.end_s));
    const auto time = [](double v) {
      return std::isinf(v) ? std::string("not reached in the window") : short_number(v, 4) + " s";
    };
    out += fmt::format("  t90 {}, overshoot {} %, settling (2 %) {}\n", time(s.t90_s),
                       short_number(s.overshoot_pct, 4), time(s.settling_time_s));
  } else {
    out += "  no step in the command: t90, overshoot and settling undefined\n";
  }
  for (const auto& a : m.actuators) {
    out += fmt::format("  actuator {:<6} peak {} of range (command {}), saturated {} s\n", a.name,
                       short_number(a.use.peak_fraction, 4),
                       short_number(a.use.peak_command_fraction, 4),
                       short_number(a.use.time_saturated_s, 4));
  }
  for (const auto& c : m.coupling) {
    out += fmt::format("  coupling {:<6} peak |{}| {} {}\n", c.axis, c.controlled,
                       short_number(c.peak, 4), unit_of(units, c.controlled));
  }
  return out;
}

void run_simulate(const SimulateArgs& a) {
  if (a.output.empty() && !a.json) {
    throw InputError("nothing to write: give -o FILE (the run as CSV) and/or --json (metrics)");
  }
  if (a.output == "-" && a.json) {
    throw InputError("-o - and --json would both write to stdout; give -o a file name");
  }
  check_output_directory(a.output, "run");
  std::optional<GainsFile> gains;
  if (!a.gains.empty()) gains = load_gains_file(a.gains);
  // A worst-case design flies the models it was tuned on too (--model NAME-worst-K).
  const TuningSpec spec =
      gains ? with_recorded_models(load_tuning_spec(a.spec), *gains, a.gains) : load_tuning_spec(a.spec);
  Architecture arch = build_architecture(spec);
  if (!gains) {
    fmt::print(stderr, "aerotune: no --gains given: simulating the spec's start values\n");
  } else {
    apply_gains(*gains, a.gains, arch);
  }
  // Fly the continuous-time models (CVODE between samples), not the
  // discretised plants the tuner uses. A computation delay has no
  // continuous form: the discretised plant is then stepped (exact at the
  // samples, held in between).
  if (spec.plant.computation_delay_samples > 0) {
    fmt::print(stderr,
               "aerotune: warning: the spec's computation delay ({} samples) has no "
               "continuous-time form: simulating the discretised plant (exact at the samples, "
               "no intersample motion)\n",
               spec.plant.computation_delay_samples);
  } else {
    std::vector<StateSpace> models;
    for (const SpecModel& m : spec.models) models.push_back(m.model.system);
    arch = with_continuous_plants(arch, models);
  }
  const ExcitationInputs excitation = read_excitation(a.excitation, arch.diagram());
  if (!excitation.injections.empty()) arch = with_actuator_excitations(arch, excitation.injections);
  const Diagram& d = arch.diagram();
  if (a.axis.empty() && excitation.injections.empty()) {
    throw InputError("--axis is required (the axis to manoeuvre)");
  }
  const AxisSpec& loop = a.axis.empty() ? d.axes.at(0) : find_axis(d, a.axis);
  const int model = find_model(arch, a.model);
  const std::map<std::string, std::string> units = signal_units(arch, model);
  const Manoeuvre man = manoeuvre_from_args(a, loop.name, unit_of(units, loop.controlled));

  ManoeuvreSimulationOptions options;
  options.simulation.points_per_sample = a.points_per_sample;
  options.simulation.rtol = a.rtol;
  options.simulation.atol = a.atol;
  options.simulation.actuator_rate_limit = rate_limits(a.rate_limit, d.plant_inputs);
  if (!(a.duration >= 0.0) || !std::isfinite(a.duration)) {
    throw InputError(fmt::format("--duration {}: must be a finite time >= 0 s", a.duration));
  }
  options.simulation.duration = a.duration;  // 0: manoeuvre end + settle time
  options.added_inputs = excitation.values;
  if (a.duration == 0.0 && !excitation.injections.empty()) {
    options.simulation.duration =
        std::max(manoeuvre_end_time(man), excitation.end_s) + options.settle_time_s;
  }
  const ManoeuvreRun run = simulate_manoeuvre(arch, model, loop.name, man, options);

  // Everything is computed; now write.
  if (!a.output.empty()) write_file_atomically(a.output, run_csv(run, units));
  if (a.json) {
    fmt::print("{}\n", metrics_json(a, arch, model, man, run, units).dump(2));
  } else {
    std::FILE* text = a.output == "-" ? stderr : stdout;
    fmt::print(text, "wrote {} ({} rows)\n", a.output, run.result.t.size());
    fmt::print(text, "{}", metrics_text(arch, model, run, units));
  }
}

}  // namespace

void register_simulate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "simulate", "Fly a manoeuvre in the hybrid simulation: the run as CSV, metrics as JSON");
  auto a = std::make_shared<SimulateArgs>();
  cmd->add_option("SPEC", a->spec, "Tuning spec (YAML)")->required();
  cmd->add_option("--gains", a->gains, "Gains file (default: the spec's start values)");
  cmd->add_option("--manoeuvre", a->manoeuvre, "step, doublet, 3211 or csv (default step)");
  cmd->add_option("--axis", a->axis,
                  "The axis (loop) to manoeuvre: roll, pitch, yaw, heave (with --excitation "
                  "alone: none needed)");
  cmd->add_option("--amplitude-deg", a->amplitude_deg,
                  "Amplitude in degrees (angle axes; converted to the plant's radians)");
  cmd->add_option("--amplitude", a->amplitude,
                  "Amplitude in the command's own units (heave: ft/s; angles: rad)");
  cmd->add_option("--step-s", a->step_s, "Pulse width T of doublet and 3-2-1-1 (s, default 1)");
  cmd->add_option("--start-s", a->start_s, "When the manoeuvre starts (s, default 1)");
  cmd->add_option("--csv-command", a->csv_command,
                  "Command table for --manoeuvre csv: header t,value (command units)");
  cmd->add_option("--excitation", a->excitation,
                  "Signals to add at actuators (aerotune excite's CSV; columns dlat or dlat_sid "
                  "...): an identification flight");
  cmd->add_option("--model", a->model, "Model to fly (default: the spec's first)");
  cmd->add_option("--duration", a->duration,
                  "Simulated time (s; default: the manoeuvre's end + 5 s)");
  cmd->add_option("--points-per-sample", a->points_per_sample,
                  "Output rows per controller sample (default 10; 1 = samples only)");
  cmd->add_option("--rtol", a->rtol, "CVODE relative tolerance (default 1e-8)");
  cmd->add_option("--atol", a->atol, "CVODE absolute tolerance, plant-state units (default 1e-10)");
  cmd->add_option("--rate-limit", a->rate_limit,
                  "Actuator rate limit, units/s: R for every actuator, or NAME=R,...")
      ->delimiter(',');
  cmd->add_option("-o,--output", a->output, "Write the run here as CSV (atomically; - = stdout)");
  cmd->add_flag("--json", a->json, "Print the metrics as JSON");
  cmd->callback([a] { run_simulate(*a); });
}

}  // namespace aerotune::cli
