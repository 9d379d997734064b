// aerotune montecarlo SPEC --gains G --samples N [--seed S] [--threads T]
// [-o mc.csv] [--json]: the design on samples of the spec's uncertain
// parameters: the share of samples meeting each goal, the distribution of
// every margin and step metric, the worst sample and its parameters.
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "aerotune/core/error.hpp"
#include "aerotune/io/gains_file.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "aerotune/uncertainty/monte_carlo.hpp"
#include "cli/commands.hpp"
#include "cli/format.hpp"
#include "cli/output.hpp"

namespace aerotune::cli {

namespace {

struct MonteCarloCommandOptions {
  std::string spec;
  std::string gains;
  int samples = 0;
  std::uint64_t seed = 1;
  int threads = 0;
  std::string output;
  bool json = false;
};

// The names of the uncertain parameters of the sampled models (union, in
// order of first appearance): the CSV's and the report's parameter columns.
struct ParameterColumn {
  std::string name;
  std::vector<int> index_per_model;  // per spec model: its parameter index, -1 when absent
};

std::vector<ParameterColumn> parameter_columns(const TuningSpec& spec, const std::vector<int>& models) {
  std::vector<ParameterColumn> out;
  for (const int m : models) {
    const auto& ps = spec.models[m].model.parametric->parameters();
    for (const int i : uncertain_parameter_indices(ps)) {
      auto it = std::find_if(out.begin(), out.end(), [&](const auto& c) { return c.name == ps[i].name; });
      if (it == out.end()) {
        out.push_back({ps[i].name, std::vector<int>(spec.models.size(), -1)});
        it = out.end() - 1;
      }
      it->index_per_model[m] = i;
    }
  }
  return out;
}

Json distribution_json(const Distribution& d) {
  return {{"count", d.count},       {"min", number_or_null(d.min)}, {"p1", number_or_null(d.p1)},
          {"p5", number_or_null(d.p5)}, {"p50", number_or_null(d.p50)}, {"p95", number_or_null(d.p95)},
          {"p99", number_or_null(d.p99)}, {"max", number_or_null(d.max)}};
}

std::string csv_number(double v) { return std::isnan(v) ? std::string() : format_exact(v); }

std::string samples_csv(const TuningSpec& spec, const MonteCarloResult& r,
                        const std::vector<ParameterColumn>& columns) {
  std::vector<std::string> header = {"sample", "model"};
  for (const auto& c : columns) header.push_back(c.name);
  header.push_back("stable");
  for (const MonteCarloGoal& g : r.goals) header.push_back(g.name);
  for (const std::string& p : r.points) {
    header.push_back(p + ".disk_margin");
    header.push_back(p + ".gm_db");
    header.push_back(p + ".pm_deg");
  }
  for (const std::string& a : r.axes) {
    header.push_back(a + ".t90_s");
    header.push_back(a + ".overshoot_pct");
    header.push_back(a + ".peak_actuator");
  }
  std::string out = fmt::format("{}\n", fmt::join(header, ","));
  for (const MonteCarloSample& s : r.samples) {
    std::vector<std::string> row = {std::to_string(s.index), spec.models[s.model].name};
    for (const auto& c : columns) {
      const int i = c.index_per_model[s.model];
      row.push_back(i < 0 ? std::string() : format_exact(s.values[i]));
    }
    row.push_back(s.stable ? "1" : "0");
    for (const double v : s.goal_values) row.push_back(csv_number(v));
    for (std::size_t p = 0; p < r.points.size(); ++p) {
      row.push_back(csv_number(s.disk_margin[p]));
      row.push_back(csv_number(s.gain_margin_db[p]));
      row.push_back(csv_number(s.phase_margin_deg[p]));
    }
    for (std::size_t a = 0; a < r.axes.size(); ++a) {
      row.push_back(csv_number(s.t90_s[a]));
      row.push_back(csv_number(s.overshoot_pct[a]));
      row.push_back(csv_number(s.peak_actuator[a]));
    }
    out += fmt::format("{}\n", fmt::join(row, ","));
  }
  return out;
}

Json worst_sample_json(const TuningSpec& spec, const MonteCarloResult& r,
                       const std::vector<ParameterColumn>& columns) {
  if (r.worst_sample < 0) return nullptr;
  const MonteCarloSample& s = r.samples[r.worst_sample];
  Json values = Json::object();
  for (const auto& c : columns) {
    const int i = c.index_per_model[s.model];
    if (i >= 0) values[c.name] = s.values[i];
  }
  return {{"sample", s.index},
          {"model", spec.models[s.model].name},
          {"stable", s.stable},
          {"hard", number_or_null(s.worst_hard)},
          {"goal", s.worst_hard_goal >= 0 ? Json(r.goals[s.worst_hard_goal].name) : Json(nullptr)},
          {"parameters", values}};
}

Json report_json(const MonteCarloCommandOptions& c, const TuningSpec& spec,
                 const MonteCarloResult& r, const std::vector<int>& models,
                 const std::vector<ParameterColumn>& columns) {
  Json j;
  j["spec"] = spec.path;
  j["gains"] = c.gains;
  j["samples"] = static_cast<int>(r.samples.size());
  j["samples_per_model"] = c.samples;
  j["seed"] = c.seed;
  j["threads"] = r.threads;
  j["time_s"] = r.time_s;
  Json sampled = Json::array();
  for (const int m : models) sampled.push_back(spec.models[m].name);
  j["models"] = sampled;
  Json names = Json::array();
  for (const auto& col : columns) names.push_back(col.name);
  j["parameters"] = names;
  j["unstable"] = r.unstable;
  Json goals = Json::array();
  for (const MonteCarloGoal& g : r.goals) {
    goals.push_back({{"name", g.name},
                     {"kind", g.kind},
                     {"hard", g.hard},
                     {"applied", g.applied},
                     {"met", g.met},
                     {"share_met", number_or_null(g.share_met)},
                     {"values", distribution_json(g.values)},
                     {"worst_sample", g.worst_sample >= 0 ? Json(r.samples[g.worst_sample].index)
                                                          : Json(nullptr)}});
  }
  j["goals"] = goals;
  Json margins = Json::array();
  for (std::size_t p = 0; p < r.points.size(); ++p) {
    margins.push_back({{"point", r.points[p]},
                       {"disk_margin", distribution_json(r.disk_margin[p])},
                       {"gain_margin_db", distribution_json(r.gain_margin_db[p])},
                       {"phase_margin_deg", distribution_json(r.phase_margin_deg[p])}});
  }
  j["margins"] = margins;
  Json steps = Json::array();
  for (std::size_t a = 0; a < r.axes.size(); ++a) {
    steps.push_back({{"axis", r.axes[a]},
                     {"t90_s", distribution_json(r.t90_s[a])},
                     {"overshoot_pct", distribution_json(r.overshoot_pct[a])},
                     {"peak_actuator", distribution_json(r.peak_actuator[a])}});
  }
  j["steps"] = steps;
  j["worst_sample"] = worst_sample_json(spec, r, columns);
  j["csv"] = c.output.empty() ? Json(nullptr) : Json(c.output);
  Json notes = Json::array();
  notes.push_back("a margin or step metric of an unstable sample is left out of its distribution "
                  "(count says how many samples have a number); infinite margins count as +inf");
  j["notes"] = notes;
  return j;
}

std::string cell(double v) { return std::isnan(v) ? std::string("-") : short_number(v, 4); }

std::string distribution_row(const std::string& label, const std::string& quantity,
                             const Distribution& d) {
  return fmt::format("  {:<8} {:<14} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}\n", label, quantity,
                     cell(d.min), cell(d.p1), cell(d.p5), cell(d.p50), cell(d.p95), cell(d.p99),
                     cell(d.max));
}

std::string report_text(const MonteCarloCommandOptions& c, const TuningSpec& spec,
                        const MonteCarloResult& r, const std::vector<int>& models,
                        const std::vector<ParameterColumn>& columns) {
  std::vector<std::string> sampled, names;
  for (const int m : models) sampled.push_back(spec.models[m].name);
  for (const auto& col : columns) names.push_back(col.name);
  std::string out = fmt::format("Monte Carlo: {} samples of {} ({}), seed {}, {} threads, {:.2f} s\n",
                                r.samples.size(), fmt::join(sampled, ", "), fmt::join(names, ", "),
                                c.seed, r.threads, r.time_s);
  out += fmt::format("  unstable samples: {} of {}\n", r.unstable, r.samples.size());
  out += "\nGoals (value <= 1 meets a goal; share of the samples meeting it)\n";
  out += fmt::format("  {:<24} {:<22} {:<5} {:>13} {:>8} {:>9} {:>9} {:>9}\n", "goal", "kind", "hard",
                     "met", "share", "p50", "p95", "max");
  for (const MonteCarloGoal& g : r.goals) {
    out += fmt::format("  {:<24} {:<22} {:<5} {:>13} {:>7}% {:>9} {:>9} {:>9}\n", g.name, g.kind,
                       g.hard ? "yes" : "no", fmt::format("{}/{}", g.met, g.applied),
                       std::isnan(g.share_met) ? std::string("-") : fmt::format("{:.1f}", 100.0 * g.share_met),
                       cell(g.values.p50), cell(g.values.p95), cell(g.values.max));
  }
  const std::string head = fmt::format("  {:<8} {:<14} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}\n", "", "",
                                       "min", "p1", "p5", "p50", "p95", "p99", "max");
  out += "\nMargins at each analysis point (loop at a time, other loops closed)\n" + head;
  for (std::size_t p = 0; p < r.points.size(); ++p) {
    out += distribution_row(r.points[p], "disk alpha", r.disk_margin[p]);
    out += distribution_row("", "GM dB", r.gain_margin_db[p]);
    out += distribution_row("", "PM deg", r.phase_margin_deg[p]);
  }
  out += "\nUnit command step per axis\n" + head;
  for (std::size_t a = 0; a < r.axes.size(); ++a) {
    out += distribution_row(r.axes[a], "t90 s", r.t90_s[a]);
    out += distribution_row("", "overshoot %", r.overshoot_pct[a]);
    out += distribution_row("", "peak actuator", r.peak_actuator[a]);
  }
  if (r.worst_sample >= 0) {
    const MonteCarloSample& s = r.samples[r.worst_sample];
    std::vector<std::string> values;
    for (const auto& col : columns) {
      const int i = col.index_per_model[s.model];
      if (i >= 0) values.push_back(fmt::format("{} = {}", col.name, short_number(s.values[i])));
    }
    out += fmt::format("\nWorst sample: {} of {}, hard {} ({}){}: {}\n", s.index,
                       spec.models[s.model].name, cell(s.worst_hard),
                       s.worst_hard_goal >= 0 ? r.goals[s.worst_hard_goal].name : "-",
                       s.stable ? "" : ", unstable", fmt::join(values, ", "));
  }
  if (!c.output.empty()) out += fmt::format("\nSamples written to {}\n", c.output);
  return out;
}

void run_montecarlo(const MonteCarloCommandOptions& c) {
  const TuningSpec spec = load_tuning_spec(c.spec);
  Architecture arch = build_architecture(spec);
  apply_gains(load_gains_file(c.gains), c.gains, arch);
  MonteCarloOptions options;
  options.samples = c.samples;
  options.seed = c.seed;
  options.threads = c.threads;
  std::string message;
  if (!validate(options, &message)) throw InputError(message);
  const std::vector<int> models = uncertain_models(spec);
  if (!c.output.empty()) check_output_directory(c.output, "samples CSV");
  // A progress bar on a terminal only: a pipe or a log gets the report.
  if (isatty(fileno(stderr)) == 1) {
    options.progress = [](int done, int total) {
      constexpr int kWidth = 30;
      if (done != total && done % std::max(1, total / 200) != 0) return;
      const int filled = static_cast<int>(static_cast<long long>(kWidth) * done / total);
      fmt::print(stderr, "\r  [{}{}] {}/{} samples", std::string(filled, '#'),
                 std::string(kWidth - filled, '.'), done, total);
      std::fflush(stderr);
    };
  }
  const MonteCarloResult r = run_monte_carlo(spec, arch.parameter_values(), options);
  if (options.progress) fmt::print(stderr, "\n");
  const std::vector<ParameterColumn> columns = parameter_columns(spec, models);
  if (!c.output.empty()) write_file_atomically(c.output, samples_csv(spec, r, columns));
  write_to_stdout(c.json ? report_json(c, spec, r, models, columns).dump(2) + "\n"
                         : report_text(c, spec, r, models, columns));
}

}  // namespace

void register_montecarlo_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "montecarlo",
      "The design on samples of the spec's uncertain parameters: goals met, margins, steps");
  auto c = std::make_shared<MonteCarloCommandOptions>();
  cmd->add_option("SPEC", c->spec, "Tuning spec (YAML) naming a model with uncertain parameters")
      ->required();
  cmd->add_option("--gains", c->gains, "Gains file of the design")->required();
  cmd->add_option("--samples", c->samples, "Samples per uncertain model")->required();
  cmd->add_option("--seed", c->seed, "Seed of the samples (default 1)");
  cmd->add_option("--threads", c->threads, "Worker threads (0: every core); never changes the result");
  cmd->add_option("-o,--output", c->output, "CSV of every sample (written atomically)");
  cmd->add_flag("--json", c->json, "Machine-readable report");
  cmd->callback([c] { run_montecarlo(*c); });
}

}  // namespace aerotune::cli
