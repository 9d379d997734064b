// aerotune fit STRUCTURE.yaml --frf frf/ [--records rec1.csv ...] -o model.yaml [--json]
//   [--hold-s T] [--name NAME] [--time t]
// A parametric model fitted to measured frequency responses (the folder
// `aerotune frf` writes), then its time-stage parameters to flight records
// by output error, then checked against every record in the time domain;
// the result is a parametric model file with the fitted values and their
// Cramér-Rao bounds as the parameters' uncertainty.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"
#include "aerotune/core/text.hpp"
#include "aerotune/ident/model_identification.hpp"
#include "aerotune/ident/parametric_fit_model.hpp"
#include "aerotune/io/csv_table.hpp"
#include "aerotune/io/fit_structure.hpp"
#include "aerotune/io/model_file.hpp"
#include "cli/commands.hpp"
#include "cli/format.hpp"
#include "cli/output.hpp"

namespace aerotune::cli {

namespace {

namespace fs = std::filesystem;

struct FitArgs {
  std::string structure;
  std::string frf;
  std::vector<std::string> records;
  std::string time = "t";
  std::string name;
  double hold_s = 0.0;
  std::string output;
  bool json = false;
};

std::string pair_name(const std::string& input, const std::string& output) { return input + "-to-" + output; }

// The pair's CSV from `aerotune frf -o DIR`: hz, mag_db, phase_deg, coherence.
MeasuredResponse read_pair(const std::string& dir, const FitPair& pair, double hold_s) {
  const std::string path = (fs::path(dir) / (pair_name(pair.input, pair.output) + ".csv")).string();
  if (!fs::is_regular_file(path)) {
    std::vector<std::string> present;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      if (e.path().extension() == ".csv") present.push_back(e.path().stem().string());
    }
    std::sort(present.begin(), present.end());
    throw InputError(fmt::format("{}: no measured response for {} -> {}: {} does not exist{}", pair.location,
                                 pair.input, pair.output, path,
                                 present.empty() ? std::string(" (the folder has no pair CSV)")
                                                 : did_you_mean(pair_name(pair.input, pair.output), present)));
  }
  CsvRequest request;
  request.numbers = {"hz"};
  request.optional_numbers = {"mag_db", "phase_deg", "coherence"};
  request.increasing = "hz";
  const CsvTable t = read_csv_columns(path, request);
  MeasuredResponse r;
  r.input = pair.input;
  r.output = pair.output;
  r.from_hz = pair.from_hz;
  r.to_hz = pair.to_hz;
  for (Eigen::Index k = 0; k < t.rows(); ++k) {
    r.hz.push_back(t.columns[0](k));
    r.mag_db.push_back(t.columns[1](k));
    // Records of held actuators measure the hold's half-sample lag too,
    // 180 f T deg, which the continuous model must not have (tune
    // discretises the plant with the hold again).
    r.phase_deg.push_back(t.columns[2](k) + 180.0 * t.columns[0](k) * hold_s);
    r.coherence.push_back(t.columns[3](k));
  }
  int inside = 0;
  for (std::size_t k = 0; k < r.hz.size(); ++k) {
    if (r.hz[k] >= r.from_hz && r.hz[k] <= r.to_hz && std::isfinite(r.mag_db[k]) && std::isfinite(r.phase_deg[k]) &&
        std::isfinite(r.coherence[k]))
      ++inside;
  }
  if (inside == 0) {
    throw InputError(fmt::format("{}: {} has no finite point between {} and {} Hz", pair.location, path,
                                 short_number(pair.from_hz), short_number(pair.to_hz)));
  }
  return r;
}

// Records: the time column, every model input, and the model outputs the
// first record has (every record must have the same).
TimeRecords read_records(const std::vector<std::string>& paths, const std::string& time, const StateSpace& model) {
  TimeRecords out;
  const CsvTable first = read_csv_table(paths.front(), {time}, time);
  std::vector<std::string> header;
  for (const CsvColumn& c : first.header) header.push_back(c.name);
  for (const Channel& o : model.outputs()) {
    if (std::find(header.begin(), header.end(), o.name) != header.end()) out.outputs.push_back(o.name);
  }
  if (out.outputs.empty()) {
    std::vector<std::string> outputs;
    for (const Channel& o : model.outputs()) outputs.push_back(o.name);
    throw InputError(fmt::format("{}:{}: no column is a model output (the model's outputs: {})", paths.front(),
                                 first.header_line, join(outputs)));
  }
  std::vector<std::string> names = {time};
  for (const Channel& i : model.inputs()) names.push_back(i.name);
  names.insert(names.end(), out.outputs.begin(), out.outputs.end());
  const auto nu = static_cast<Eigen::Index>(model.num_inputs());
  const auto ny = static_cast<Eigen::Index>(out.outputs.size());
  for (const std::string& path : paths) {
    const CsvTable t = read_csv_table(path, names, time);
    if (t.rows() < 2) throw InputError(fmt::format("{}:{}: a record needs samples", path, t.header_line));
    const Eigen::VectorXd& tt = t.columns[0];
    const double ts = tt(1) - tt(0);
    for (Eigen::Index k = 1; k < tt.size(); ++k) {
      if (std::abs(tt(k) - tt(k - 1) - ts) > 1e-3 * ts) {
        throw InputError(fmt::format("{}:{}: {} advances by {} s; the record is sampled every {} s (fit needs "
                                     "uniform sampling)",
                                     path, t.lines[static_cast<std::size_t>(k)], time,
                                     format_exact(tt(k) - tt(k - 1)), format_exact(ts)));
      }
    }
    TimeRecord r;
    r.name = path;
    r.sample_time = ts;
    r.inputs.resize(t.rows(), nu);
    r.outputs.resize(t.rows(), ny);
    for (Eigen::Index c = 0; c < nu; ++c) r.inputs.col(c) = t.columns[static_cast<std::size_t>(1 + c)];
    for (Eigen::Index c = 0; c < ny; ++c) r.outputs.col(c) = t.columns[static_cast<std::size_t>(1 + nu + c)];
    out.records.push_back(std::move(r));
  }
  return out;
}

Json result_json(const IdentificationResult& r) {
  Json parameters = Json::object();
  for (const IdentifiedParameter& p : r.parameters) {
    parameters[p.name] = {{"value", p.value},
                          {"cr_bound", number_or_null(p.cramer_rao)},
                          {"insensitivity", number_or_null(p.insensitivity)},
                          {"free", p.free}};
  }
  Json cost = Json::object();
  for (const PairCost& c : r.frequency.costs) cost[pair_name(c.input, c.output)] = c.cost;
  cost["average"] = r.frequency.average_cost;
  Json correlated = Json::array();
  for (const CorrelatedPair& c : r.correlated) correlated.push_back({c.first, c.second, c.correlation});
  Json time = Json::object();
  if (r.time) {
    for (const OutputMatch& m : r.time->match.outputs) {
      time[m.output] = {{"tic", number_or_null(m.tic)}, {"rms", number_or_null(m.rms)}};
    }
  }
  return {{"parameters", parameters}, {"cost", cost}, {"correlated", correlated}, {"time_domain", time}};
}

std::string bound_text(double v) {
  if (std::isnan(v)) return "-";
  if (std::isinf(v)) return "undetermined";
  return short_number(v, 4);
}

std::string percent_text(double bound, double value) {
  if (!std::isfinite(bound) || value == 0.0) return "-";
  return short_number(100.0 * bound / std::abs(value), 3) + "%";
}

std::string result_text(const IdentificationResult& r, const std::string& output) {
  std::string out = fmt::format("{:<12} {:>12} {:>12} {:>7} {:>12} {:>7}  {}\n", "parameter", "value", "CR bound",
                                "CR%", "insens.", "I%", "");
  for (const IdentifiedParameter& p : r.parameters) {
    std::string flag = !p.free ? "fixed" : (p.time_stage ? "time stage" : "");
    if (p.fitted && !p.meets_guides) flag += flag.empty() ? "outside the guides" : ", outside the guides";
    out += fmt::format("{:<12} {:>12} {:>12} {:>7} {:>12} {:>7}  {}\n", p.name, short_number(p.value, 6),
                       bound_text(p.cramer_rao), percent_text(p.cramer_rao, p.value), bound_text(p.insensitivity),
                       percent_text(p.insensitivity, p.value), flag);
  }
  out += "\ncost per pair (guide: average <= 100, one pair <= 150-200)\n";
  for (const PairCost& c : r.frequency.costs) {
    out += fmt::format("  {:<16} {:>10} ({} points)\n", pair_name(c.input, c.output), short_number(c.cost, 4),
                       c.points);
  }
  out += fmt::format("  {:<16} {:>10}\n", "average", short_number(r.frequency.average_cost, 4));
  if (!r.correlated.empty()) {
    out += "\ncorrelated parameters\n";
    for (const CorrelatedPair& c : r.correlated) {
      out += fmt::format("  {} / {}: {}\n", c.first, c.second, short_number(c.correlation, 3));
    }
  }
  if (r.time) {
    out += "\ntime-domain match (guide: TIC <= 0.25-0.3)\n";
    for (const OutputMatch& m : r.time->match.outputs) {
      out += fmt::format("  {:<8} TIC {:>8}  rms {}\n", m.output, short_number(m.tic, 3), short_number(m.rms, 4));
    }
  }
  for (const std::string& n : r.notes) out += "note: " + n + "\n";
  out += fmt::format("wrote {}\n", output);
  return out;
}

void run_fit(const FitArgs& a) {
  if (a.output.empty() || a.output == "-") throw InputError("fit needs -o MODEL.yaml: the fitted model file");
  if (!fs::is_directory(a.frf)) {
    throw InputError(fmt::format("--frf {}: not a folder (give the folder `aerotune frf -o` wrote)", a.frf));
  }
  check_output_directory(a.output, "fitted model");
  const FitStructure structure = load_fit_structure(a.structure);
  std::vector<MeasuredResponse> data;
  if (!(a.hold_s >= 0.0) || !std::isfinite(a.hold_s)) {
    throw InputError(fmt::format("--hold-s {}: expected the records' sample time in s (>= 0)", a.hold_s));
  }
  for (const FitPair& p : structure.pairs) data.push_back(read_pair(a.frf, p, a.hold_s));
  TimeRecords records;
  if (!a.records.empty()) records = read_records(a.records, a.time, structure.model.system);

  const ParametricStateSpace& parametric = *structure.model.parametric;
  const FitModel model = parametric_fit_model(parametric, structure.input_delays());
  IdentificationResult result = identify_model(model, data, a.records.empty() ? nullptr : &records);

  std::vector<InputDelay> delays;
  for (const FitDelay& d : structure.delays) delays.push_back(d.delay);
  Model fitted;
  fitted.name = a.name.empty() ? structure.model.name : a.name;
  fitted.metadata = structure.model.metadata;
  fitted.parametric = identified_parametric_model(parametric, result, delays, &result.notes);
  fitted.system = fitted.parametric->nominal();
  fitted.state_descriptions = structure.model.state_descriptions;
  for (const FitDelay& d : structure.delays) {
    for (int k = 0; k < d.delay.order; ++k) {
      fitted.state_descriptions.push_back(fmt::format(
          "Pade state {} of {} of the delay {}", k + 1, d.delay.order,
          parametric.parameters()[static_cast<std::size_t>(d.delay.parameter)].name));
    }
  }
  fitted.state_descriptions.resize(static_cast<std::size_t>(fitted.system.num_states()));
  fitted.input_descriptions = structure.model.input_descriptions;
  fitted.output_descriptions = structure.model.output_descriptions;
  auto& extra = fitted.metadata.extra;
  extra["fit_structure"] = a.structure;
  extra["fit_frf"] = a.frf;
  if (a.hold_s > 0.0) extra["fit_hold_s"] = format_exact(a.hold_s);
  for (const PairCost& c : result.frequency.costs) extra["fit_cost_" + pair_name(c.input, c.output)] = format_exact(c.cost);
  extra["fit_cost_average"] = format_exact(result.frequency.average_cost);
  if (result.time) {
    extra["fit_records"] = join(a.records);
    for (const OutputMatch& m : result.time->match.outputs) {
      extra["fit_tic_" + m.output] = format_exact(m.tic);
      extra["fit_rms_" + m.output] = format_exact(m.rms);
    }
  }
  fitted.metadata.description = fmt::format(
      "Identified by aerotune fit from the structure {} and the responses in {}: each fitted parameter's sd is "
      "its Cramer-Rao bound (one standard deviation); metadata.extra holds the cost per pair (fit_cost_*) and "
      "the time-domain match (fit_tic_*, fit_rms_*).",
      a.structure, a.frf);
  extra.erase("variant");  // the structure's, not the fitted model's
  const std::string text = model_file_text(
      fitted, fmt::format("Written by aerotune fit from {} and {}.\nEach fitted parameter's sd is its Cramer-Rao "
                          "bound; metadata.extra holds the cost per pair and the time-domain match.",
                          a.structure, a.frf));
  parse_model(text, a.output);  // the file reads back, or nothing is written
  write_file_atomically(a.output, text);
  write_to_stdout(a.json ? result_json(result).dump(2) + "\n" : result_text(result, a.output));
}

}  // namespace

void register_fit_command(CLI::App& app) {
  auto a = std::make_shared<FitArgs>();
  CLI::App* cmd = app.add_subcommand(
      "fit", "Fit a parametric model to measured frequency responses (and time records); write the model");
  cmd->add_option("STRUCTURE", a->structure,
                  "Fit structure: a parametric model file with delays and the pairs to match")
      ->required();
  cmd->add_option("--frf", a->frf, "Folder of measured responses, as `aerotune frf -o` writes it")->required();
  cmd->add_option("--records", a->records,
                  "Flight records (CSV: time, every model input, measured outputs): the time-stage fit and "
                  "the time-domain match");
  cmd->add_option("--time", a->time, "Time column of the records (default t)");
  cmd->add_option("--hold-s", a->hold_s,
                  "Sample time (s) of records whose actuators were held (zero-order hold): its half-sample "
                  "lag is taken out of the measured phase, so the fitted continuous model excludes it");
  cmd->add_option("--name", a->name, "Name of the fitted model (default: the structure's)");
  cmd->add_option("-o,--output", a->output, "The fitted model file (YAML)")->required();
  cmd->add_flag("--json", a->json, "Print the parameters, costs, correlations and time-domain match as JSON");
  cmd->callback([a] { run_fit(*a); });
}

}  // namespace aerotune::cli
