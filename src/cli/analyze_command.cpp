// aerotune analyze SPEC [--gains GAINS] [--json]: closed-loop poles, margins
// at every analysis point (loop at a time), peak |S| / |T|, command steps,
// and every spec goal on every model.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "aerotune/architecture/analysis.hpp"
#include "aerotune/io/gains_file.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "aerotune/uncertainty/recorded_models.hpp"
#include "cli/analyze_report.hpp"
#include "cli/commands.hpp"
#include "cli/format.hpp"
#include "cli/goal_report.hpp"
#include "cli/output.hpp"
#include "cli/progress_line.hpp"

namespace aerotune::cli {

namespace {

void note_if_infinite(Json& notes, const char* field, double value, const char* why) {
  if (!std::isfinite(value)) notes.push_back(fmt::format("{}: {} ({})", field, value > 0 ? "+inf" : "-inf", why));
}

double hz(double rad_s) { return rad_s / kTwoPi; }

// An entry whose numbers mean nothing (an unstable loop): every number null,
// every list empty, and the reason as its one note.
void without_numbers(Json& entry, const std::string& why) {
  for (auto& [key, value] : entry.items()) {
    if (value.is_number()) value = nullptr;
    if (value.is_array()) value = Json::array();
  }
  entry["notes"] = Json::array({why});
}

// Text for people: "-" where there is no number, "inf" where it is infinite.
std::string cell(double value, int digits) {
  return std::isnan(value) ? std::string("-") : short_number(value, digits);
}

}  // namespace

Json analysis_json(const TuningSpec& spec, const Architecture& arch,
                   const ArchitectureAnalysis& a) {
  Json j;
  j["spec"] = spec.path;
  Json params = Json::object();
  for (int i = 0; i < arch.num_parameters(); ++i) {
    params[arch.parameter_ref(i).name] = arch.parameter(i).value;
  }
  j["parameters"] = params;
  Json models = Json::array();
  for (const auto& m : a.models) {
    Json poles = Json::array();
    for (const auto& p : m.poles) {
      poles.push_back({{"re", p.value.real()}, {"im", p.value.imag()},
                       {"wn_rad_s", number_or_null(p.wn_rad_s)}, {"zeta", number_or_null(p.zeta)}});
    }
    models.push_back({{"name", arch.model_name(m.model)},
                      {"stable", m.stable},
                      {"spectral_radius", m.spectral_radius},
                      {"min_decay_rate", number_or_null(m.min_decay_rate)},
                      {"unstable_axes", m.unstable_axes},
                      {"poles_z", poles}});
  }
  j["models"] = models;
  Json loops = Json::array();
  for (const auto& l : a.loops) {
    const ClassicalMargins& c = l.margins.classical;
    const DiskMargin& d = l.margins.disk;
    Json notes = Json::array();
    note_if_infinite(notes, "gain_margin_db", c.gain_margin_db, "no phase crossover");
    note_if_infinite(notes, "gain_margin_up_db", c.gain_margin_up_db, "no gain increase destabilises");
    note_if_infinite(notes, "gain_margin_down_db", c.gain_margin_down_db, "no gain reduction destabilises");
    note_if_infinite(notes, "phase_margin_deg", c.phase_margin_deg, "no gain crossover");
    note_if_infinite(notes, "disk_gain_margin_db", d.gain_margin_db, "disk margin alpha >= 2");
    Json gc = Json::array(), pc = Json::array();
    for (const auto& g : c.gain_crossovers) gc.push_back({{"hz", hz(g.frequency_rad_s)}, {"phase_margin_deg", g.phase_margin_deg}});
    for (const auto& p : c.phase_crossovers) pc.push_back({{"hz", hz(p.frequency_rad_s)}, {"gain_margin_db", p.gain_margin_db}});
    loops.push_back({{"point", l.point},
                     {"model", arch.model_name(l.model)},
                     {"gain_margin_db", number_or_null(c.gain_margin_db)},
                     {"gain_margin_up_db", number_or_null(c.gain_margin_up_db)},
                     {"gain_margin_down_db", number_or_null(c.gain_margin_down_db)},
                     {"phase_margin_deg", number_or_null(c.phase_margin_deg)},
                     {"gm_crossover_hz", number_or_null(hz(c.gain_margin_rad_s))},
                     {"pm_crossover_hz", number_or_null(hz(c.phase_margin_rad_s))},
                     {"disk_margin", number_or_null(d.alpha)},
                     {"disk_gain_margin_db", number_or_null(d.gain_margin_db)},
                     {"disk_phase_margin_deg", number_or_null(d.phase_margin_deg)},
                     {"disk_margin_hz", number_or_null(hz(d.frequency_rad_s))},
                     {"peak_sensitivity_db", number_or_null(l.margins.peak_sensitivity_db)},
                     {"peak_sensitivity_hz", number_or_null(hz(l.margins.peak_sensitivity_rad_s))},
                     {"peak_complementary_db", number_or_null(l.margins.peak_complementary_db)},
                     {"peak_complementary_hz", number_or_null(hz(l.margins.peak_complementary_rad_s))},
                     {"gain_crossovers", gc},
                     {"phase_crossovers", pc},
                     {"notes", notes}});
    if (!l.valid) without_numbers(loops.back(), l.note);
  }
  j["loops"] = loops;
  Json steps = Json::array();
  for (const auto& s : a.steps) {
    Json notes = Json::array();
    note_if_infinite(notes, "t90_s", s.metrics.t90_s, "never reaches 90 %");
    note_if_infinite(notes, "settling_time_s", s.metrics.settling_time_s, "not settled within the horizon");
    steps.push_back({{"axis", s.axis},
                     {"model", arch.model_name(s.model)},
                     {"t90_s", number_or_null(s.metrics.t90_s)},
                     {"rise_time_s", number_or_null(s.metrics.rise_time_s)},
                     {"overshoot_pct", number_or_null(s.metrics.overshoot_pct)},
                     {"settling_time_s", number_or_null(s.metrics.settling_time_s)},
                     {"peak_actuator", number_or_null(s.metrics.peak_actuator)},
                     {"notes", notes}});
    if (!s.valid) without_numbers(steps.back(), s.note);
  }
  j["steps"] = steps;
  return j;
}

std::string analysis_text(const TuningSpec& spec, const Architecture& arch,
                          const ArchitectureAnalysis& a) {
  std::string out = fmt::format("Spec: {} ({} models, {} tunable parameters)\n", spec.path,
                                arch.num_models(), arch.tunable_parameters().size());
  out += "\nClosed loop\n";
  out += fmt::format("  {:<14} {:>8} {:>16} {:>16}  {}\n", "model", "stable", "spectral radius",
                     "min decay 1/s", "unstable axes");
  for (const auto& m : a.models) {
    out += fmt::format("  {:<14} {:>8} {:>16.9f} {:>16}  {}\n", arch.model_name(m.model),
                       m.stable ? "yes" : "NO", m.spectral_radius, cell(m.min_decay_rate, 4),
                       m.unstable_axes.empty() ? std::string(m.stable ? "" : "-")
                                               : join(m.unstable_axes));
  }
  std::vector<std::string> notes;  // the unstable entries' notes, once each
  const auto note_once = [&notes](const std::string& note) {
    if (std::find(notes.begin(), notes.end(), note) == notes.end()) notes.push_back(note);
  };
  out += "\nMargins at each analysis point (loop at a time, other loops closed)\n";
  out += fmt::format("  {:<8} {:<14} {:>9} {:>9} {:>9} {:>9} {:>9} {:>7} {:>9} {:>8} {:>9}\n", "point",
                     "model", "GM dB", "at Hz", "GMdown", "PM deg", "at Hz", "disk", "diskGM", "diskPM",
                     "|S| dB");
  for (const auto& l : a.loops) {
    if (!l.valid) {
      out += fmt::format("  {:<8} {:<14} {:>9}  (unstable: no margins)\n", l.point,
                         arch.model_name(l.model), "-");
      note_once(l.note);
      continue;
    }
    const ClassicalMargins& c = l.margins.classical;
    out += fmt::format("  {:<8} {:<14} {:>9} {:>9} {:>9} {:>9} {:>9} {:>7} {:>9} {:>8} {:>9}\n", l.point,
                       arch.model_name(l.model), cell(c.gain_margin_db, 4),
                       cell(hz(c.gain_margin_rad_s), 4), cell(c.gain_margin_down_db, 4),
                       cell(c.phase_margin_deg, 4), cell(hz(c.phase_margin_rad_s), 4),
                       cell(l.margins.disk.alpha, 3), cell(l.margins.disk.gain_margin_db, 3),
                       cell(l.margins.disk.phase_margin_deg, 3),
                       cell(l.margins.peak_sensitivity_db, 4));
  }
  out += "\nCommand steps (unit step)\n";
  out += fmt::format("  {:<8} {:<14} {:>8} {:>10} {:>11} {:>13}\n", "axis", "model", "t90 s", "overshoot%",
                     "settling s", "peak actuator");
  for (const auto& s : a.steps) {
    if (!s.valid) {
      out += fmt::format("  {:<8} {:<14} {:>8}  (diverges)\n", s.axis, arch.model_name(s.model), "-");
      note_once(fmt::format("{} on {}: {}", s.axis, arch.model_name(s.model), s.note));
      continue;
    }
    out += fmt::format("  {:<8} {:<14} {:>8} {:>10} {:>11} {:>13}\n", s.axis, arch.model_name(s.model),
                       cell(s.metrics.t90_s, 4), cell(s.metrics.overshoot_pct, 4),
                       cell(s.metrics.settling_time_s, 4), cell(s.metrics.peak_actuator, 4));
  }
  if (!notes.empty()) {
    out += "\nNotes\n";
    for (const auto& n : notes) out += "  " + n + "\n";
  }
  return out;
}

void register_analyze_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("analyze", "Closed-loop poles, margins, sensitivity peaks and steps on every model");
  auto spec_path = std::make_shared<std::string>();
  auto gains_path = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  auto out = std::make_shared<std::string>();
  cmd->add_option("SPEC", *spec_path, "Tuning spec (YAML)")->required();
  cmd->add_option("--gains", *gains_path, "Gains file to analyse (default: the spec's start values)");
  cmd->add_option("-o,--output", *out, "Write the report here (atomically) instead of stdout");
  cmd->add_flag("--json", *json, "Machine-readable output");
  cmd->callback([=] {
    check_output_directory(*out, "report");
    ProgressLine progress("analyze");
    progress.stage("reading the spec and its models");
    std::optional<GainsFile> gains;
    if (!gains_path->empty()) gains = load_gains_file(*gains_path);
    // A worst-case design is analysed on the models it was tuned on.
    const TuningSpec spec = gains ? with_recorded_models(load_tuning_spec(*spec_path), *gains, *gains_path)
                                  : load_tuning_spec(*spec_path);
    progress.stage("building the architecture");
    Architecture arch = build_architecture(spec);
    if (gains) apply_gains(*gains, *gains_path, arch);
    progress.stage("closed-loop poles, margins and steps");
    const ArchitectureAnalysis a = analyze_architecture(arch, analysis_options(spec));
    // The spec's goals at these gains, by the code path `tune` reports with.
    progress.stage("the spec's goals");
    const GoalEvaluation goals = evaluate_spec_goals(spec, arch, make_spec_goals(spec, arch));
    progress.finish();
    std::string text;
    if (*json) {
      Json j = analysis_json(spec, arch, a);
      add_goals_json(goals, j);
      text = j.dump(2) + "\n";
    } else {
      text = analysis_text(spec, arch, a) + "\nGoals (value <= 1 meets a goal)\n" + goals_table(goals);
    }
    write_file_atomically(out->empty() ? "-" : *out, text);
  });
}

}  // namespace aerotune::cli
