// aerotune sweep SPEC [--axis roll|pitch|yaw|heave|all] [--from-hz F]
// [--step-hz S] [--to-hz T] [--step-deg 30] [-o sweep.csv] [--gains-out FILE]
// [--json]: raise each command filter's wn, re-tuning, until a hard goal
// fails or the actuators are fully used for a large step.
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>

#include "aerotune/core/error.hpp"
#include "aerotune/io/gains_file.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "aerotune/core/suggest.hpp"
#include "aerotune/sweep/sweep.hpp"
#include "cli/commands.hpp"
#include "cli/format.hpp"
#include "cli/output.hpp"

namespace aerotune::cli {

namespace {

struct SweepCommandOptions {
  std::string spec;
  std::string axis = "all";
  double from_hz = std::nan(""), step_hz = 0.1, to_hz = std::nan(""), tolerance_hz = 0.02;
  double step_deg = 30.0, rate_step = 5.0, actuator_limit = 1.0, simulation_s = 5.0;
  bool together = false;
  bool no_second_phase = false;
  int starts = 1;
  std::uint64_t seed = 0;
  int threads = 0;
  bool has_seed = false, has_threads = false;
  std::string backend;
  std::string csv, gains_out;
  bool json = false, quiet = false;
};

std::vector<std::string> split_axes(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::string csv_number(double v) { return std::isfinite(v) ? format_exact(v) : (std::isnan(v) ? "" : (v > 0 ? "inf" : "-inf")); }

std::string csv_text(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string steps_csv(const SweepResult& r, const std::vector<std::string>& models) {
  std::string out = "axis,phase,wn_hz,t90_ref_s";
  for (const std::string& m : models) out += ",t90_s_" + m;
  out += ",soft,hard,feasible,worst_goal,worst_model,worst_value,peak_actuator,peak_actuator_on,"
         "ok,stopped_by,evaluations,time_s\n";
  for (const SweepStep& s : r.steps) {
    std::string axes;
    for (const std::string& a : s.axes) axes += (axes.empty() ? "" : "+") + a;
    out += fmt::format("{},{},{},{}", csv_text(axes), s.phase, csv_number(s.wn_hz),
                       csv_number(s.t90_reference_s));
    for (double t : s.t90_by_model_s) out += "," + csv_number(t);
    out += fmt::format(",{},{},{},{},{},{},{},{},{},{},{},{}\n", csv_number(s.soft),
                       csv_number(s.hard), s.feasible ? "true" : "false", csv_text(s.worst_goal),
                       csv_text(s.worst_model), csv_number(s.worst_value),
                       csv_number(s.peak_actuator), csv_text(s.peak_actuator_name),
                       s.ok ? "true" : "false", csv_text(s.stopped_by), s.evaluations,
                       csv_number(s.time_s));
  }
  return out;
}

Json step_json(const SweepStep& s) {
  Json t90 = Json::array();
  for (double t : s.t90_by_model_s) t90.push_back(number_or_null(t));
  return {{"axes", s.axes},
          {"phase", s.phase},
          {"wn_hz", s.wn_hz},
          {"t90_reference_s", number_or_null(s.t90_reference_s)},
          {"t90_s_by_model", t90},
          {"soft", number_or_null(s.soft)},
          {"hard", number_or_null(s.hard)},
          {"feasible", s.feasible},
          {"worst_goal", s.worst_goal},
          {"worst_model", s.worst_model},
          {"worst_value", number_or_null(s.worst_value)},
          {"peak_actuator", number_or_null(s.peak_actuator)},
          {"peak_actuator_on", s.peak_actuator_name},
          {"ok", s.ok},
          {"stopped_by", s.stopped_by},
          {"second_phase", {{"refined", s.refined},
                            {"soft_sum_before", number_or_null(s.soft_sum_before)},
                            {"soft_sum_after", number_or_null(s.soft_sum_after)}}},
          {"evaluations", s.evaluations},
          {"time_s", s.time_s}};
}

void run_sweep_command(const SweepCommandOptions& c) {
  const TuningSpec spec = load_tuning_spec(c.spec);
  SweepOptions o;
  if (c.axis != "all") o.axes = split_axes(c.axis);
  o.from_hz = c.from_hz;
  o.step_hz = c.step_hz;
  o.to_hz = c.to_hz;
  o.tolerance_hz = c.tolerance_hz;
  o.together = c.together;
  o.second_phase = !c.no_second_phase;
  o.step_deg = c.step_deg;
  o.rate_step = c.rate_step;
  o.actuator_limit = c.actuator_limit;
  o.simulation_s = c.simulation_s;
  o.tune = spec.tuning;
  o.tune.starts = c.starts;
  if (c.has_seed) o.tune.seed = c.seed;
  if (c.has_threads) o.tune.threads = c.threads;
  parse_backend_flag(c.backend, &o.tune.backend);
  check_output_directory(c.csv, "sweep table");
  check_output_directory(c.gains_out, "gains file");

  const bool progress = !c.quiet && isatty(fileno(stderr)) == 1;
  SweepProgress report;
  if (progress) {
    report = [](const SweepStep& s) {
      std::string axes;
      for (const std::string& a : s.axes) axes += (axes.empty() ? "" : "+") + a;
      fmt::print(stderr, "  {:<6} {:<6} wn {:.3f} Hz: soft {}, hard {}, actuator {} -> {} ({:.1f} s)\n",
                 axes, s.phase, s.wn_hz, short_number(s.soft, 3), short_number(s.hard, 4),
                 short_number(s.peak_actuator, 3), s.ok ? "ok" : s.stopped_by, s.time_s);
      return true;
    };
  }
  const SweepResult r = run_sweep(spec, o, report);

  std::vector<std::string> models;
  for (const SpecModel& m : spec.models) models.push_back(m.name);
  if (!c.csv.empty()) write_file_atomically(c.csv, steps_csv(r, models));
  if (!c.gains_out.empty()) write_file_atomically(c.gains_out, format_gains_file(r.gains));

  if (c.json) {
    Json j;
    j["spec"] = spec.path;
    Json axes = Json::array();
    for (const SweepAxisResult& a : r.axes) {
      Json notes = Json::array();
      if (std::isnan(a.wn_hz)) notes.push_back("wn_hz: null, even the first step failed");
      axes.push_back({{"axis", a.axis},
                      {"wn_hz", number_or_null(a.wn_hz)},
                      {"stopped_by", a.stopped_by},
                      {"t90_s", number_or_null(a.t90_s)},
                      {"t90_reference_s", number_or_null(a.t90_reference_s)},
                      {"peak_actuator", number_or_null(a.peak_actuator)},
                      {"start_hz", number_or_null(a.start_hz)},
                      {"notes", notes}});
    }
    j["axes"] = axes;
    Json steps = Json::array();
    for (const SweepStep& s : r.steps) steps.push_back(step_json(s));
    j["steps"] = steps;
    j["feasible"] = r.feasible;
    j["together"] = o.together;
    j["time_s"] = r.time_s;
    j["gains_file"] = c.gains_out.empty() ? Json(nullptr) : Json(c.gains_out);
    write_file_atomically("-", j.dump(2) + "\n");
  } else {
    std::string out = fmt::format("Sweep of {} ({}), {} steps, {:.1f} s\n", spec.path,
                                  o.together ? "axes together" : "one axis at a time",
                                  r.steps.size(), r.time_s);
    out += fmt::format("  {:<8} {:>9} {:>11}  {:<34} {:>8} {:>12} {:>14}\n", "axis", "start Hz",
                       "highest Hz", "stopped by", "t90 s", "filter t90 s", "peak actuator");
    for (const SweepAxisResult& a : r.axes) {
      out += fmt::format("  {:<8} {:>9} {:>11}  {:<34} {:>8} {:>12} {:>14}\n", a.axis,
                         short_number(a.start_hz, 4), short_number(a.wn_hz, 4), a.stopped_by,
                         short_number(a.t90_s, 3), short_number(a.t90_reference_s, 3),
                         short_number(a.peak_actuator, 3));
    }
    out += o.second_phase ? "  (second phase on: after each re-tune the other soft pieces lowered, the worst held)\n"
                          : "  (second phase off)\n";
    out += fmt::format("Final gains: {}{}\n", r.feasible ? "every hard goal met" : "HARD GOALS NOT MET",
                       c.gains_out.empty() ? " (not written: give --gains-out FILE)"
                                           : ", written to " + c.gains_out);
    write_file_atomically("-", out);
  }
  if (!r.feasible) throw NumericalError("sweep: the final gains do not meet every hard goal");
}

}  // namespace

void register_sweep_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "sweep", "Raise each command filter's wn, re-tuning, until a hard goal fails or the "
               "actuators saturate for a large step");
  auto c = std::make_shared<SweepCommandOptions>();
  cmd->add_option("SPEC", c->spec, "Tuning spec (YAML)")->required();
  cmd->add_option("--axis", c->axis, "Axis to sweep (roll, pitch, yaw, heave, a comma list, or all)")
      ->capture_default_str();
  cmd->add_option("--from-hz", c->from_hz, "First wn (Hz; default each axis's spec value)");
  cmd->add_option("--step-hz", c->step_hz, "wn step (Hz)")->capture_default_str();
  cmd->add_option("--to-hz", c->to_hz, "Highest wn tried (Hz; default 0.4 x Nyquist)");
  cmd->add_option("--tolerance-hz", c->tolerance_hz, "Bisection tolerance (Hz)")->capture_default_str();
  cmd->add_option("--step-deg", c->step_deg, "Large step on an angle axis (deg)")->capture_default_str();
  cmd->add_option("--rate-step", c->rate_step, "Large step on a rate-only axis (command units)")
      ->capture_default_str();
  cmd->add_option("--actuator-limit", c->actuator_limit,
                  "Actuator command fraction of its half-range that counts as saturated")
      ->capture_default_str();
  cmd->add_option("--simulation-s", c->simulation_s, "Simulated time of the large step (s)")
      ->capture_default_str();
  cmd->add_flag("--together", c->together, "Move every swept axis at once (default: one at a time)");
  cmd->add_flag("--no-second-phase", c->no_second_phase,
                "Skip the second phase (lowering every soft goal but the worst after each re-tune)");
  cmd->add_option("--starts", c->starts,
                  "Starts per re-tune (1: warm start from the previous step's gains)")
      ->capture_default_str();
  CLI::Option* seed = cmd->add_option("--seed", c->seed, "Seed of the random starts");
  CLI::Option* threads = cmd->add_option("--threads", c->threads, "Worker threads (0: every core)");
  cmd->add_option("--backend", c->backend, "Solver: nlopt or ipopt");
  cmd->add_option("-o,--output", c->csv, "Every step tried, as CSV (written atomically)");
  cmd->add_option("--gains-out", c->gains_out, "Write the final gains here (atomically)");
  cmd->add_flag("--json", c->json, "Machine-readable summary and steps");
  cmd->add_flag("--quiet", c->quiet, "No progress on the terminal");
  cmd->callback([=] {
    c->has_seed = seed->count() > 0;
    c->has_threads = threads->count() > 0;
    run_sweep_command(*c);
  });
}

}  // namespace aerotune::cli
