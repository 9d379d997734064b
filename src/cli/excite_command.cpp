// aerotune excite KIND [--name a,b] [--amplitude A[,B]] [--rate 100] ...
//   -o signals.csv [--json]
// The excitation signals a flight computer injects, as CSV t[s],<name>[unit]
// at its sample rate, with a summary (band, amplitude, duration, crest
// factor, the band actually excited). KIND: step, doublet, 3211, 2311,
// sweep, gbn, multisine, or schedule (--signal KIND on each name in turn).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"
#include "aerotune/core/text.hpp"
#include "aerotune/ident/excitation.hpp"
#include "cli/commands.hpp"
#include "cli/format.hpp"
#include "cli/output.hpp"

namespace aerotune::cli {

namespace {

struct ExciteArgs {
  std::string kind;
  std::string signal;  // schedule: the kind on each axis
  std::vector<std::string> names = {"sid"};
  std::string unit = "1";
  double rate_hz = 100.0;
  std::vector<double> amplitude;
  double dt = 1.0;
  double from_hz = 0.0, to_hz = 0.0;
  double duration = 0.0;
  double fade_in_s = 0.0, fade_out_s = 0.0;
  int periods = 1;
  int crest_iterations = ExcitationOptions{}.crest_iterations;
  double start_s = 0.0, end_s = 0.0;
  double gap_s = 5.0;
  unsigned long long seed = 1;
  std::vector<double> range;
  std::string output;
  bool json = false;
};

std::string column(const std::string& name, const std::string& unit) {
  return unit.empty() ? name : fmt::format("{}[{}]", name, unit);
}

std::string signals_csv(const Excitation& e, const std::string& unit) {
  std::vector<std::string> header = {"t[s]"};
  for (const auto& n : e.names) header.push_back(column(n, unit));
  std::string out = join(header, ",") + "\n";
  for (Eigen::Index k = 0; k < e.t.size(); ++k) {
    out += format_exact(e.t(k));
    for (Eigen::Index c = 0; c < e.signals.cols(); ++c) {
      out += ',';
      out += format_exact(e.signals(k, c));
    }
    out += '\n';
  }
  return out;
}

bool uses_band(ExcitationKind k) {
  return k == ExcitationKind::kSweep || k == ExcitationKind::kGbn || k == ExcitationKind::kMultisine;
}

Json summary_json(const ExciteArgs& a, const ExcitationOptions& o, const Excitation& e) {
  Json j;
  j["kind"] = a.kind;
  if (a.kind == "schedule") j["signal"] = to_string(o.kind);
  j["names"] = e.names;
  j["unit"] = a.unit;
  j["rate_hz"] = o.rate_hz;
  j["samples"] = e.t.size();
  j["duration_s"] = e.t.size() > 0 ? e.t(e.t.size() - 1) : 0.0;
  j["amplitude"] = o.amplitude;
  if (uses_band(o.kind)) {
    j["band"] = {{"from_hz", o.from_hz}, {"to_hz", o.to_hz}};
  } else {
    j["band"] = nullptr;
    j["pulse_width_s"] = o.pulse_width_s;
  }
  double crest = 0.0, from = std::numeric_limits<double>::infinity(), to = 0.0;
  Json signals = Json::array();
  for (const ExcitationSignalSummary& s : e.summary) {
    crest = std::max(crest, s.crest_factor);
    from = std::min(from, s.excited_from_hz);
    to = std::max(to, s.excited_to_hz);
    Json sj = {{"name", s.name},
               {"amplitude", s.amplitude},
               {"peak", s.peak},
               {"rms", s.rms},
               {"crest_factor", s.crest_factor},
               {"excited_band", {{"from_hz", s.excited_from_hz}, {"to_hz", s.excited_to_hz}}},
               {"active", {{"from_s", s.active_from_s}, {"to_s", s.active_to_s}}}};
    if (!s.harmonics.empty()) sj["harmonics"] = s.harmonics;
    signals.push_back(sj);
  }
  j["crest_factor"] = crest;
  j["excited_band"] = {{"from_hz", number_or_null(from)},
                       {"to_hz", to},
                       {"criterion",
                        "one-sided power spectrum, averaged over 1/12-decade bands, within 20 dB "
                        "of its largest band"}};
  j["signals"] = signals;
  if (o.kind == ExcitationKind::kSweep) {
    j["recommended_min_duration_s"] = e.recommended_min_duration_s;
    j["sweep_end_s"] = e.sweep_end_s;
  }
  if (o.kind == ExcitationKind::kGbn) {
    j["switching_probability"] = e.switching_probability;
    j["mean_hold_s"] = e.mean_hold_s;
    j["recommended_min_duration_s"] = e.recommended_min_duration_s;
  }
  if (o.kind == ExcitationKind::kMultisine) j["period_s"] = e.period_s;
  if (a.kind == "schedule") j["gap_s"] = a.gap_s;
  j["notes"] = e.notes;
  return j;
}

std::string summary_text(const ExcitationOptions& o, const Excitation& e) {
  std::string out = fmt::format("{}: {} signal(s), {} samples at {} Hz ({} s)\n", to_string(o.kind),
                                e.names.size(), e.t.size(), short_number(o.rate_hz),
                                short_number(e.t.size() > 0 ? e.t(e.t.size() - 1) : 0.0));
  for (const ExcitationSignalSummary& s : e.summary) {
    out += fmt::format("  {:<12} peak {}, crest factor {}, excites {}-{} Hz, active {}-{} s\n",
                       s.name, short_number(s.peak, 4), short_number(s.crest_factor, 4),
                       short_number(s.excited_from_hz, 3), short_number(s.excited_to_hz, 3),
                       short_number(s.active_from_s, 5), short_number(s.active_to_s, 5));
  }
  for (const std::string& n : e.notes) out += "  note: " + n + "\n";
  return out;
}

void run_excite(const ExciteArgs& a) {
  const bool schedule = a.kind == "schedule";
  ExcitationOptions o;
  if (schedule) {
    if (a.signal.empty())
      throw InputError("excite schedule needs --signal KIND (the signal flown on each axis)");
    o.kind = parse_excitation_kind(a.signal);
  } else {
    std::vector<std::string> kinds = excitation_kind_names();
    kinds.push_back("schedule");
    if (std::find(kinds.begin(), kinds.end(), a.kind) == kinds.end()) {
      throw InputError(fmt::format("excite: unknown kind '{}'{} (one of: {})", a.kind,
                                   did_you_mean(a.kind, kinds), join(kinds)));
    }
    if (!a.signal.empty()) throw InputError("--signal is only used with excite schedule");
    o.kind = parse_excitation_kind(a.kind);
  }
  if (a.amplitude.empty()) throw InputError("--amplitude is required (actuator units)");
  o.amplitude = a.amplitude;
  o.rate_hz = a.rate_hz;
  o.pulse_width_s = a.dt;
  o.from_hz = a.from_hz;
  o.to_hz = a.to_hz;
  o.duration_s = a.duration;
  o.fade_in_s = a.fade_in_s;
  o.fade_out_s = a.fade_out_s;
  o.periods = a.periods;
  o.crest_iterations = a.crest_iterations;
  o.start_s = a.start_s;
  o.end_s = a.end_s;
  o.seed = a.seed;
  if (!a.range.empty()) {
    if (a.range.size() != 2) throw InputError("--range takes LOWER,UPPER (actuator units)");
    o.lower = a.range[0];
    o.upper = a.range[1];
  }
  if (uses_band(o.kind) && (a.from_hz == 0.0 || a.to_hz == 0.0 || a.duration == 0.0)) {
    throw InputError(fmt::format("{} needs --from-hz, --to-hz and --duration", to_string(o.kind)));
  }
  for (const std::string& n : a.names) {
    if (n.empty() || n.find_first_of(",[]\"") != std::string::npos)
      throw InputError(fmt::format("--name '{}': a column name without , [ ] or quotes", n));
  }
  check_output_directory(a.output, "excitation signals");
  const Excitation e =
      schedule ? make_excitation_schedule(a.names, o, a.gap_s) : make_excitation(a.names, o);
  const std::string csv = signals_csv(e, a.unit);
  if (a.output.empty() || a.output == "-") {
    if (a.json) throw InputError("--json with the CSV on stdout: give -o FILE for the CSV");
    write_file_atomically("-", csv);
    return;
  }
  write_file_atomically(a.output, csv);
  write_file_atomically("-", a.json ? summary_json(a, o, e).dump(2) + "\n" : summary_text(o, e));
}

}  // namespace

void register_excite_command(CLI::App& app) {
  auto a = std::make_shared<ExciteArgs>();
  CLI::App* cmd = app.add_subcommand(
      "excite", "Excitation signals to inject at the actuators, as CSV t[s],<name>[unit]");
  cmd->add_option("KIND", a->kind,
                  "step, doublet, 3211, 2311, sweep, gbn, multisine, or schedule")
      ->required();
  cmd->add_option("--name", a->names,
                  "Signal name(s), one column each (default sid); several: independent GBN, "
                  "orthogonal multisines, or a schedule's axes")
      ->delimiter(',');
  cmd->add_option("--unit", a->unit, "Unit of the signals (the actuator's; default 1)");
  cmd->add_option("--amplitude", a->amplitude,
                  "Amplitude (actuator units): one, or one per name")
      ->delimiter(',');
  cmd->add_option("--rate", a->rate_hz, "Sample rate of the flight computer (Hz, default 100)");
  cmd->add_option("--dt", a->dt, "Pulse width of step, doublet, 3211, 2311 (s, default 1)");
  cmd->add_option("--from-hz", a->from_hz, "Lowest frequency to excite (sweep, gbn, multisine)");
  cmd->add_option("--to-hz", a->to_hz, "Highest frequency to excite (sweep, gbn, multisine)");
  cmd->add_option("--duration", a->duration,
                  "Length of the sweep, GBN or multisine (s; a sweep ends on the last zero "
                  "crossing before it)");
  cmd->add_option("--fade-in-s", a->fade_in_s, "Sweep fade-in (s; default one period of --from-hz)");
  cmd->add_option("--fade-out-s", a->fade_out_s, "Sweep fade-out (s; default two periods of --to-hz)");
  cmd->add_option("--periods", a->periods, "Multisine periods in --duration (default 1)");
  cmd->add_option("--crest-iterations", a->crest_iterations,
                  "Multisine crest-factor passes after Schroeder's phases (default 200)");
  cmd->add_option("--start-s", a->start_s, "Quiet time before the signal (s, default 0)");
  cmd->add_option("--end-s", a->end_s, "Quiet time after the signal (s, default 0)");
  cmd->add_option("--gap-s", a->gap_s, "Schedule: quiet time between axes (s, default 5)");
  cmd->add_option("--signal", a->signal, "Schedule: the kind flown on each axis in turn");
  cmd->add_option("--seed", a->seed, "GBN seed (default 1)");
  cmd->add_option("--range", a->range,
                  "Actuator range LOWER,UPPER: a signal leaving it is an error, never clipped")
      ->delimiter(',');
  cmd->add_option("-o,--output", a->output, "Write the CSV here (atomically; default stdout)");
  cmd->add_flag("--json", a->json, "Print the summary as JSON (with -o)");
  cmd->callback([a] { run_excite(*a); });
}

}  // namespace aerotune::cli
