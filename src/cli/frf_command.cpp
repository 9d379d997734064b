// aerotune frf REC.csv [REC2.csv ...] --inputs a,b --outputs p,q
//   [--instruments a_sid,b_sid] --from-hz F --to-hz T [--points N]
//   [--windows 5] -o DIR [--json]
// Frequency responses from flight records: one CSV per input-output pair
// (hz,mag_db,phase_deg,coherence,re,im,random_error) in DIR, and an index.
// Every record is read and checked before anything is computed or written.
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
#include "aerotune/core/text.hpp"
#include "aerotune/ident/frequency_response_estimate.hpp"
#include "aerotune/io/csv_table.hpp"
#include "cli/commands.hpp"
#include "cli/format.hpp"
#include "cli/output.hpp"

namespace aerotune::cli {

namespace {

struct FrfArgs {
  std::vector<std::string> records;
  std::vector<std::string> inputs, outputs, instruments;
  std::string time = "t";
  double from_hz = 0.0, to_hz = 0.0;
  int points = FrfOptions{}.points;
  int windows = FrfOptions{}.windows;
  double overlap = FrfOptions{}.overlap;
  double max_window_s = 0.0, min_window_s = 0.0;
  std::string output;
  bool json = false;
};

struct ReadRecords {
  FrfData data;
  std::vector<std::string> units;  // per channel, inputs + outputs + instruments
};

ReadRecords read_records(const FrfArgs& a, const FrfOptions& options) {
  std::vector<std::string> names = {a.time};
  std::set<std::string> seen = {a.time};
  for (const auto* list : {&a.inputs, &a.outputs, &a.instruments}) {
    for (const std::string& n : *list) {
      if (!seen.insert(n).second)
        throw InputError(fmt::format("column '{}' is named twice in --inputs/--outputs/--instruments", n));
      names.push_back(n);
    }
  }
  ReadRecords out;
  out.data.inputs = a.inputs;
  out.data.outputs = a.outputs;
  out.data.instruments = a.instruments;
  double longest = 0.0;
  std::string longest_file;
  int longest_line = 0;
  for (const std::string& path : a.records) {
    const CsvTable table = read_csv_table(path, names, a.time);
    const int last_line = table.rows() > 0 ? table.lines.back() : table.header_line;
    if (table.rows() < 2) {
      throw InputError(fmt::format("{}:{}: {} row(s): a record needs samples", path, last_line,
                                   table.rows()));
    }
    const Eigen::VectorXd& t = table.columns[0];
    if (out.data.sample_time == 0.0) out.data.sample_time = t(1) - t(0);
    const double ts = out.data.sample_time;
    for (Eigen::Index k = 1; k < t.size(); ++k) {
      const double step = t(k) - t(k - 1);
      if (std::abs(step - ts) > 1e-3 * ts) {
        throw InputError(fmt::format(
            "{}:{}: {} advances by {} s from the previous row; the records are sampled every {} s "
            "(frf needs uniform sampling, e.g. simulate --points-per-sample 1)",
            path, table.lines[static_cast<std::size_t>(k)], a.time, format_exact(step),
            format_exact(ts)));
      }
    }
    Eigen::MatrixXd m(table.rows(), static_cast<Eigen::Index>(names.size() - 1));
    for (std::size_t c = 1; c < names.size(); ++c) m.col(static_cast<Eigen::Index>(c - 1)) = table.columns[c];
    out.data.records.push_back(m);
    if (out.units.empty()) {
      for (std::size_t c = 1; c < names.size(); ++c) {
        for (const CsvColumn& h : table.header)
          if (h.name == names[c]) out.units.push_back(h.unit);
      }
    }
    const double seconds = static_cast<double>(table.rows()) * ts;
    if (seconds > longest) {
      longest = seconds;
      longest_file = path;
      longest_line = last_line;
    }
  }
  FrfOptions checked = options;
  if (longest < checked.minimum_record_s() * (1.0 - 1e-12)) {
    throw InputError(fmt::format(
        "{}:{}: the record ends after {} s{}; --from-hz {} Hz needs at least {} s ({} periods of "
        "{} Hz per window): record longer, or raise --from-hz",
        longest_file, longest_line, short_number(longest),
        a.records.size() > 1 ? " (the longest given)" : "", short_number(a.from_hz),
        short_number(checked.minimum_record_s()), short_number(checked.min_cycles),
        short_number(a.from_hz)));
  }
  return out;
}

std::string pair_file(const FrfPair& p) { return p.input + "-to-" + p.output + ".csv"; }

std::string pair_csv(const FrfResult& r, const FrfPair& p) {
  std::string out = "hz,mag_db,phase_deg,coherence,re,im,random_error\n";
  const std::vector<double> phase = unwrapped_phase_deg(p.h);
  for (std::size_t i = 0; i < r.frequencies_hz.size(); ++i) {
    const double mag = std::abs(p.h[i]);
    out += fmt::format("{},{},{},{},{},{},{}\n", format_exact(r.frequencies_hz[i]),
                       format_exact(20.0 * std::log10(mag)), format_exact(phase[i]),
                       format_exact(p.coherence[i]), format_exact(p.h[i].real()),
                       format_exact(p.h[i].imag()), format_exact(p.random_error[i]));
  }
  return out;
}

Json index_json(const FrfArgs& a, const ReadRecords& rr, const FrfResult& r) {
  Json j;
  j["records"] = a.records;
  j["sample_time_s"] = rr.data.sample_time;
  j["inputs"] = a.inputs;
  j["outputs"] = a.outputs;
  j["instruments"] = a.instruments;
  j["grid"] = {{"from_hz", a.from_hz}, {"to_hz", a.to_hz}, {"points", a.points}, {"spacing", "log"}};
  Json windows = Json::array();
  for (const FrfWindowSummary& w : r.windows) {
    windows.push_back({{"seconds", w.seconds},
                       {"samples", w.samples},
                       {"hop", w.hop},
                       {"segments", w.segments},
                       {"effective_averages", w.effective_averages},
                       {"used_from_hz", w.from_hz}});
  }
  j["windows"] = windows;
  Json correlations = Json::array();
  for (const ChannelCorrelation& c : r.correlations) {
    correlations.push_back({{"set", c.set},
                            {"primary", c.primary},
                            {"secondary", c.secondary},
                            {"mean_coherence", number_or_null(c.mean_coherence)},
                            {"secondary_db", number_or_null(c.secondary_db)},
                            {"case", to_string(c.result)}});
  }
  j["correlations"] = correlations;
  const std::size_t nu = a.inputs.size();
  Json pairs = Json::array();
  for (const FrfPair& p : r.pairs) {
    const auto in = std::find(a.inputs.begin(), a.inputs.end(), p.input) - a.inputs.begin();
    const auto out = std::find(a.outputs.begin(), a.outputs.end(), p.output) - a.outputs.begin();
    const std::string& iu = rr.units[static_cast<std::size_t>(in)];
    const std::string& ou = rr.units[nu + static_cast<std::size_t>(out)];
    const bool identified = p.method != FrfMethod::kNotIdentified;
    Json pj = {{"input", p.input},
               {"output", p.output},
               {"file", identified ? Json(pair_file(p)) : Json(nullptr)},
               {"method", to_string(p.method)},
               {"unit", (ou.empty() ? "?" : ou) + " per " + (iu.empty() ? "?" : iu)}};
    pj["coherent"] = {{"threshold", FrfOptions{}.coherence_threshold},
                      {"from_hz", number_or_null(p.coherent_from_hz)},
                      {"to_hz", number_or_null(p.coherent_to_hz)},
                      {"points", p.coherent_points}};
    if (!p.note.empty()) pj["note"] = p.note;
    pairs.push_back(pj);
  }
  j["pairs"] = pairs;
  Json notes = Json(r.notes);
  notes.push_back(
      "coherent.from_hz/to_hz: the lowest and highest grid frequency with coherence above the "
      "threshold (null when none)");
  notes.push_back("phase_deg is unwrapped along the grid; a value that could not be estimated is nan");
  j["notes"] = notes;
  return j;
}

std::string index_text(const FrfResult& r) {
  std::string out;
  for (const FrfWindowSummary& w : r.windows) {
    out += fmt::format("window {:>8} s: {} segments, {} averages, used from {} Hz\n",
                       short_number(w.seconds, 4), w.segments, short_number(w.effective_averages, 4),
                       short_number(w.from_hz, 3));
  }
  for (const ChannelCorrelation& c : r.correlations) {
    out += fmt::format("{} {} / {}: mean coherence {}, {} dB: {}\n", c.set, c.primary, c.secondary,
                       short_number(c.mean_coherence, 3), short_number(c.secondary_db, 3),
                       to_string(c.result));
  }
  for (const FrfPair& p : r.pairs) {
    out += fmt::format("{:>8} / {:<8} {:<14}", p.output, p.input, to_string(p.method));
    if (p.coherent_points > 0) {
      out += fmt::format(" coherence > 0.6 from {} to {} Hz ({} points)",
                         short_number(p.coherent_from_hz, 3), short_number(p.coherent_to_hz, 3),
                         p.coherent_points);
    } else if (p.method != FrfMethod::kNotIdentified) {
      out += " coherence never above 0.6";
    }
    out += "\n";
    if (!p.note.empty()) out += "    " + p.note + "\n";
  }
  return out;
}

void run_frf(const FrfArgs& a) {
  if (a.inputs.empty() || a.outputs.empty())
    throw InputError("frf needs --inputs and --outputs (column names of the records)");
  if (a.output.empty() || a.output == "-")
    throw InputError("frf needs -o DIR: the folder for one CSV per input-output pair");
  FrfOptions o;
  o.from_hz = a.from_hz;
  o.to_hz = a.to_hz;
  o.points = a.points;
  o.windows = a.windows;
  o.overlap = a.overlap;
  o.longest_window_s = a.max_window_s;
  o.shortest_window_s = a.min_window_s;
  if (std::filesystem::exists(a.output) && !std::filesystem::is_directory(a.output))
    throw InputError(fmt::format("-o {}: not a folder (frf writes one CSV per pair into it)", a.output));
  const ReadRecords rr = read_records(a, o);
  const FrfResult r = estimate_frequency_responses(rr.data, o);

  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(a.output, ec);
  if (ec || !fs::is_directory(a.output))
    throw InputError(fmt::format("{}: cannot create the output folder", a.output));
  // One estimate's files as a set: a failure leaves the folder as it was.
  std::vector<std::pair<std::string, std::string>> files;
  for (const FrfPair& p : r.pairs) {
    if (p.method == FrfMethod::kNotIdentified) continue;
    files.emplace_back((fs::path(a.output) / pair_file(p)).string(), pair_csv(r, p));
  }
  write_files_atomically(files);
  write_file_atomically("-", a.json ? index_json(a, rr, r).dump(2) + "\n" : index_text(r));
}

}  // namespace

void register_frf_command(CLI::App& app) {
  auto a = std::make_shared<FrfArgs>();
  CLI::App* cmd = app.add_subcommand(
      "frf", "Frequency responses from flight records (Welch, composite windows, MIMO, JIO)");
  cmd->add_option("RECORDS", a->records,
                  "Flight records: CSV with a time column and named columns (as simulate's "
                  "output); several records of one test are averaged together")
      ->required();
  cmd->add_option("--inputs", a->inputs, "Input (actuator) columns")->delimiter(',')->required();
  cmd->add_option("--outputs", a->outputs, "Output (response) columns")->delimiter(',')->required();
  cmd->add_option("--instruments", a->instruments,
                  "The injected excitation columns: the joint input-output method")
      ->delimiter(',');
  cmd->add_option("--time", a->time, "Time column (default t)");
  cmd->add_option("--from-hz", a->from_hz, "Lowest grid frequency (Hz)")->required();
  cmd->add_option("--to-hz", a->to_hz, "Highest grid frequency (Hz)")->required();
  cmd->add_option("--points", a->points, "Log-spaced grid points (default 100)");
  cmd->add_option("--windows", a->windows, "Composite window lengths (default 5)");
  cmd->add_option("--overlap", a->overlap, "Segment overlap fraction (default 0.5)");
  cmd->add_option("--max-window-s", a->max_window_s,
                  "Longest window (s; default min(longest record / 2, 10 / from-hz))");
  cmd->add_option("--min-window-s", a->min_window_s,
                  "Shortest window (s; default longest / 8, at least 8 periods of to-hz)");
  cmd->add_option("-o,--output", a->output, "Folder for the per-pair CSVs (created)")->required();
  cmd->add_flag("--json", a->json, "Print the index (pairs, files, methods, coherent band) as JSON");
  cmd->callback([a] { run_frf(*a); });
}

}  // namespace aerotune::cli
