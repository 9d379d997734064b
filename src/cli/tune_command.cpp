// aerotune tune SPEC [-o gains.yaml] [--starts N] [--seed S] [--backend
// nlopt|ipopt] [--algorithm slsqp|ccsaq] [--threads T] [--json] [--quiet]:
// one gain set for every model, hard goals met, soft goals minimised.
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "aerotune/architecture/analysis.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/io/gains_file.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "aerotune/core/suggest.hpp"
#include "aerotune/tune/tune.hpp"
#include "aerotune/uncertainty/worst_case.hpp"
#include "cli/analyze_report.hpp"
#include "cli/commands.hpp"
#include "cli/goal_report.hpp"
#include "cli/output.hpp"

namespace aerotune::cli {

namespace {

struct TuneCommandOptions {
  std::string spec;
  std::string output;
  // Numeric overrides apply only when given (CLI::Option::count() > 0).
  int starts = 1;
  std::uint64_t seed = 0;
  int threads = 0;
  double max_time_s = 0.0;
  bool has_starts = false, has_seed = false, has_threads = false, has_max_time = false;
  std::string backend;
  std::string algorithm;
  bool json = false;
  bool quiet = false;
};

// The default gains path: <spec stem>.gains.yaml in the working directory.
std::string default_gains_path(const std::string& spec_path) {
  return std::filesystem::path(spec_path).stem().string() + ".gains.yaml";
}

void apply_overrides(const TuneCommandOptions& c, TuneOptions& o) {
  if (c.has_starts) o.starts = c.starts;
  if (c.has_seed) o.seed = c.seed;
  if (c.has_threads) o.threads = c.threads;
  if (c.has_max_time) o.max_time_in_seconds = c.max_time_s;
  parse_backend_flag(c.backend, &o.backend);
  if (!c.algorithm.empty() && !parse_nlopt_algorithm(c.algorithm, &o.nlopt_algorithm)) {
    throw InputError(fmt::format("--algorithm: unknown algorithm '{}'{} (slsqp or ccsaq)",
                                 c.algorithm, did_you_mean(c.algorithm, nlopt_algorithm_names())));
  }
  std::string message;
  if (!validate(o, &message)) throw InputError(message);
}

// Three decimals, as the reference figures are quoted (soft 0.396, hard
// 1.000): a hard value of 0.9999996 must not read as a bare "1".
std::string value_text(double v) {
  return std::isfinite(v) ? fmt::format("{:.3f}", v) : short_number(v);
}

std::string soft_hard_text(double soft, double hard, bool feasible) {
  return fmt::format("soft {}, hard {} ({})", value_text(soft), value_text(hard),
                     feasible ? "feasible" : "infeasible");
}

Json active_bounds_json(const std::vector<ActiveBound>& bounds) {
  Json list = Json::array();
  for (const ActiveBound& b : bounds) {
    list.push_back({{"parameter", b.name},
                    {"value", b.value},
                    {"side", b.upper ? "upper" : "lower"},
                    {"bound", b.bound}});
  }
  return list;
}

std::string active_bounds_text(const std::vector<ActiveBound>& bounds) {
  if (bounds.empty()) return "\nNo tuned parameter ends at a bound\n";
  std::string out = fmt::format(
      "\nTuned parameters at a bound ({}): the bound, not the goals, sets these\n", bounds.size());
  for (const ActiveBound& b : bounds) {
    out += fmt::format("  {:<16} {:>12}  at its {} bound\n", b.name, format_exact(b.value),
                       b.upper ? "upper" : "lower");
  }
  return out;
}

// The uncertain parameters' values of a worst point, for reports.
std::vector<std::pair<std::string, double>> uncertain_values(const TuningSpec& spec, int model,
                                                              const Eigen::VectorXd& values) {
  std::vector<std::pair<std::string, double>> out;
  const auto& ps = spec.models[model].model.parametric->parameters();
  for (const int i : uncertain_parameter_indices(ps)) out.emplace_back(ps[i].name, values[i]);
  return out;
}

std::string values_text(const std::vector<std::pair<std::string, double>>& values) {
  std::vector<std::string> parts;
  for (const auto& [name, v] : values) parts.push_back(fmt::format("{} = {}", name, short_number(v)));
  return fmt::format("{}", fmt::join(parts, ", "));
}

Json worst_case_json(const TuningSpec& spec, const WorstCaseResult& w) {
  Json rounds = Json::array();
  for (std::size_t r = 0; r < w.rounds.size(); ++r) {
    const WorstCaseRound& round = w.rounds[r];
    Json values = Json::object();
    for (const auto& [name, v] : uncertain_values(spec, round.worst.model, round.worst.values)) values[name] = v;
    rounds.push_back({{"round", static_cast<int>(r) + 1},
                      {"models", round.models},
                      {"soft", number_or_null(round.summary.soft)},
                      {"hard", number_or_null(round.summary.hard)},
                      {"feasible", round.summary.feasible},
                      {"worst", {{"model", spec.models[round.worst.model].name},
                                 {"hard", number_or_null(round.worst.hard)},
                                 {"goal", round.worst.goal},
                                 {"parameters", values},
                                 {"evaluations", round.worst.evaluations}}},
                      {"added", round.added}});
  }
  Json added = Json::array();
  for (const SpecModel& m : w.added) added.push_back(m.name);
  return {{"converged", w.converged}, {"rounds", rounds}, {"models_added", added}, {"time_s", w.time_s}};
}

std::string worst_case_text(const TuningSpec& spec, const WorstCaseResult& w) {
  std::string out = fmt::format("\nWorst-case search ({} round{}, {}): the box of {}\n", w.rounds.size(),
                                w.rounds.size() == 1 ? "" : "s",
                                w.converged ? "no hard goal violated anywhere it looked"
                                            : "still violated: the last design does not cover the box",
                                spec.models[w.rounds.front().worst.model].name);
  for (std::size_t r = 0; r < w.rounds.size(); ++r) {
    const WorstCaseRound& round = w.rounds[r];
    out += fmt::format("  round {}: tuned on {} model{} ({}), worst hard {} ({}) at {}{}\n", r + 1,
                       round.models, round.models == 1 ? "" : "s",
                       soft_hard_text(round.summary.soft, round.summary.hard, round.summary.feasible),
                       value_text(round.worst.hard), round.worst.goal,
                       values_text(uncertain_values(spec, round.worst.model, round.worst.values)),
                       round.added ? fmt::format(": added as {}", w.added[std::count_if(
                                         w.rounds.begin(), w.rounds.begin() + static_cast<std::ptrdiff_t>(r),
                                         [](const WorstCaseRound& x) { return x.added; })].name)
                                   : "");
  }
  return out;
}

void run_tune(const TuneCommandOptions& c) {
  const TuningSpec loaded = load_tuning_spec(c.spec);
  TuneOptions options = loaded.tuning;
  apply_overrides(c, options);
  // A worst-case model: rounds of tune and search; the final set of models
  // is what the design is analysed and recorded with.
  std::optional<WorstCaseResult> worst_case;
  if (!worst_case_models(loaded).empty()) {
    WorstCaseOptions wo;
    wo.seed = options.seed;
    wo.threads = options.threads;
    TuneOptions quiet = options;
    worst_case = tune_worst_case(loaded, quiet, wo);
  }
  const TuningSpec spec = worst_case ? with_models(loaded, worst_case->added) : loaded;
  Architecture arch = build_architecture(spec);
  const std::vector<std::unique_ptr<Goal>> goals = make_spec_goals(spec, arch);
  const std::string gains_path = c.output.empty() ? default_gains_path(spec.path) : c.output;
  // Refuse an unwritable destination before spending the tune on it.
  check_output_directory(gains_path, "gains file");

  // Progress on the terminal only: a pipe or a log gets the final lines.
  const bool progress = !c.quiet && isatty(fileno(stderr)) == 1;
  if (progress) {
    options.progress = [](const TuneProgress& p) {
      fmt::print(stderr, "\r  start {} of {}: best {}, {} evaluations, {:.1f} s   ",
                 p.starts_finished, p.starts_total,
                 soft_hard_text(p.best_soft, p.best_hard, p.best_feasible), p.evaluations,
                 p.elapsed_s);
      std::fflush(stderr);
      return true;
    };
  }
  const TuneResult result =
      worst_case ? worst_case->result : tune(arch, goals, options, spec.goal_context);
  if (progress) fmt::print(stderr, "\n");
  const TuneSummary& s = result.summary;

  arch.set_parameter_values(result.parameters);
  // The report is the analysis of the gains as written, by the same code
  // path `analyze --gains` takes: it reproduces these numbers exactly.
  const GoalEvaluation e = evaluate_spec_goals(spec, arch, goals);
  GainsFile gains_file = tuned_gains_file(spec, arch, options, e);
  if (worst_case) {
    for (const SpecModel& m : worst_case->added) {
      const int of = static_cast<int>(std::find_if(loaded.models.begin(), loaded.models.end(),
                                                   [&](const SpecModel& x) {
                                                     return x.worst_case && m.name.rfind(x.name + "-worst-", 0) == 0;
                                                   }) - loaded.models.begin());
      gains_file.worst_case_models.push_back(
          {m.name, loaded.models[of].name, uncertain_values(loaded, of, m.model.parametric->values()), ""});
    }
  }
  const std::string gains_text = format_gains_file(gains_file);

  const std::string verdict =
      fmt::format("Final: {}, {} evaluations, {:.2f} s", soft_hard_text(e.soft, e.hard, e.feasible),
                  s.evaluations, worst_case ? worst_case->time_s : s.total_time_s);
  std::string report;
  if (c.json) {
    const ArchitectureAnalysis a = analyze_architecture(arch, analysis_options(spec));
    Json j = analysis_json(spec, arch, a);
    add_goals_json(e, j);
    j["time_s"] = s.total_time_s;
    j["evaluations"] = s.evaluations;
    j["iterations"] = s.iterations;
    j["starts"] = static_cast<int>(s.starts.size());
    j["best_start"] = s.best_start;
    j["seed"] = s.seed;
    j["threads"] = s.threads;
    j["backend"] = to_string(s.backend);
    j["termination"] = to_string(s.termination);
    j["message"] = s.message;
    j["active_bounds"] = active_bounds_json(s.active_bounds);
    if (worst_case) j["worst_case"] = worst_case_json(loaded, *worst_case);
    j["gains_file"] = gains_path;
    report = j.dump(2) + "\n";
  } else {
    std::string out = verdict + "\n";
    out += fmt::format("  best of {} starts: start {} ({}), seed {}, {} threads, backend {}\n",
                       s.starts.size(), s.best_start, to_string(s.starts[s.best_start].termination),
                       s.seed, s.threads,
                       s.backend == TuneBackend::kNlopt
                           ? fmt::format("nlopt {}", to_string(s.nlopt_algorithm))
                           : std::string(to_string(s.backend)));
    if (!s.message.empty()) out += fmt::format("  {}\n", s.message);
    out += "\nGoals at the tuned gains (value <= 1 meets a goal)\n";
    out += goals_table(e);
    out += active_bounds_text(s.active_bounds);
    if (worst_case) out += worst_case_text(loaded, *worst_case);
    out += fmt::format("\nGains written to {}\n", gains_path);
    report = std::move(out);
  }
  // Everything is computed: now the gains file, then the report.
  write_file_atomically(gains_path, gains_text);
  write_to_stdout(report);
  if (!e.feasible) {
    // The gains are written (they are the closest the tuner came), but the
    // run failed its purpose: say so in the exit code.
    throw NumericalError(fmt::format("tune: hard goals not met: {}", s.message));
  }
}

}  // namespace

void register_tune_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "tune", "Tune the spec's gains: every hard goal met on every model, soft goals minimised");
  auto c = std::make_shared<TuneCommandOptions>();
  cmd->add_option("SPEC", c->spec, "Tuning spec (YAML)")->required();
  cmd->add_option("-o,--output", c->output,
                  "Gains file to write (atomically; default <spec name>.gains.yaml here)");
  CLI::Option* starts = cmd->add_option("--starts", c->starts, "Number of starts (start 0: the spec's start values)");
  CLI::Option* seed = cmd->add_option("--seed", c->seed, "Seed of the random starts");
  cmd->add_option("--backend", c->backend, "Solver: nlopt or ipopt");
  cmd->add_option("--algorithm", c->algorithm, "NLopt algorithm: slsqp or ccsaq");
  CLI::Option* threads = cmd->add_option("--threads", c->threads, "Worker threads (0: every core); never changes the result");
  CLI::Option* max_time = cmd->add_option("--max-time", c->max_time_s,
                  "Wall-time limit per start (s); a limit that fires makes the result machine-dependent");
  cmd->add_flag("--json", c->json, "Machine-readable report (the analyze JSON plus the goals)");
  cmd->add_flag("--quiet", c->quiet, "No progress on the terminal");
  cmd->callback([=] {
    c->has_starts = starts->count() > 0;
    c->has_seed = seed->count() > 0;
    c->has_threads = threads->count() > 0;
    c->has_max_time = max_time->count() > 0;
    run_tune(*c);
  });
}

}  // namespace aerotune::cli
