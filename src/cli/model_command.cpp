// aerotune model info | freqresp: look at an identified-model file.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <algorithm>
#include <complex>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/lti/state_graph.hpp"
#include "aerotune/lti/analysis.hpp"
#include "aerotune/lti/frequency_response.hpp"
#include "aerotune/io/model_file.hpp"
#include "aerotune/core/suggest.hpp"
#include "cli/format.hpp"
#include "cli/commands.hpp"
#include "cli/frequency_grid.hpp"
#include "cli/output.hpp"
#include "cli/progress_line.hpp"

namespace aerotune::cli {

namespace {

void emit(const std::string& content, const std::string& output_path) {
  write_file_atomically(output_path.empty() ? "-" : output_path, content);
}

// ---------------------------------------------------------------------------
// model info

// Where a pole sits relative to the stability boundary (Re s = 0, |z| = 1).
// Eigenvalues carry a backward error of about eps ||A||, so a pole within
// kBoundaryUlps * eps * ||A||_F of the boundary cannot be told from it: such a
// pole (psi's integrator, computed as -1e-17) is reported as on the boundary.
constexpr double kBoundaryUlps = 100.0;
enum class PoleRegion { kStable, kBoundary, kUnstable };

PoleRegion pole_region(const Pole& pole, bool discrete, double tolerance) {
  const double distance = discrete ? std::abs(pole.value) - 1.0 : pole.value.real();
  if (std::abs(distance) <= tolerance) return PoleRegion::kBoundary;
  return distance < 0.0 ? PoleRegion::kStable : PoleRegion::kUnstable;
}

Json channels_json(const Channels& channels, const std::vector<std::string>& descriptions) {
  Json list = Json::array();
  for (std::size_t i = 0; i < channels.size(); ++i) {
    list.push_back({{"name", channels[i].name},
                    {"unit", channels[i].unit},
                    {"description", i < descriptions.size() ? descriptions[i] : ""}});
  }
  return list;
}

struct PoleSummary {
  std::vector<Pole> poles;
  bool stable = false;      // every pole strictly inside, none within round-off of the boundary
  int unstable_count = 0;   // Re s > tol, or |z| > 1 + tol
  int boundary_count = 0;   // within tol of the boundary
  double tolerance = 0.0;   // kBoundaryUlps * eps * ||A||_F
  double abscissa = 0.0;    // largest real part of the (equivalent continuous) poles, 1/s
};

PoleSummary summarize_poles(const StateSpace& sys) {
  PoleSummary s;
  s.poles = poles(sys);
  s.tolerance = kBoundaryUlps * std::numeric_limits<double>::epsilon() * sys.a().norm();
  for (const auto& p : s.poles) {
    const PoleRegion region = pole_region(p, sys.is_discrete(), s.tolerance);
    s.unstable_count += region == PoleRegion::kUnstable ? 1 : 0;
    s.boundary_count += region == PoleRegion::kBoundary ? 1 : 0;
  }
  // From the poles above: the eigenvalues are computed once.
  s.abscissa = sys.num_states() > 0 ? spectral_abscissa(s.poles, sys.sample_time()) : -INFINITY;
  s.stable = s.abscissa < 0.0 && s.boundary_count == 0;
  return s;
}

const char* uncertainty_kind_name(UncertaintyKind kind) {
  switch (kind) {
    case UncertaintyKind::kRange: return "range";
    case UncertaintyKind::kNormal: return "normal";
    case UncertaintyKind::kNone: break;
  }
  return "none";
}

Json parameters_json(const Model& model) {
  Json list = Json::array();
  if (!model.parametric) return list;
  for (const ModelParameter& p : model.parametric->parameters()) {
    Json u = nullptr;
    if (p.uncertain()) {
      u = {{"kind", uncertainty_kind_name(p.uncertainty.kind)},
           {"lower", p.uncertainty.lower},
           {"upper", p.uncertainty.upper}};
      if (p.uncertainty.kind == UncertaintyKind::kNormal) {
        u["sd"] = p.uncertainty.sd;
        u["box_sigmas"] = p.uncertainty.box_sigmas;
      }
    }
    list.push_back({{"name", p.name},
                    {"value", p.value},
                    {"unit", p.unit},
                    {"description", p.description},
                    {"lower", number_or_null(p.lower)},
                    {"upper", number_or_null(p.upper)},
                    {"free", p.free},
                    {"uncertainty", u}});
  }
  return list;
}

// One line per parameter: value, uncertainty, bounds, unit, description.
std::string parameter_table(const Model& model) {
  if (!model.parametric) return "";
  const auto& ps = model.parametric->parameters();
  std::size_t width = 4;
  for (const ModelParameter& p : ps) width = std::max(width, p.name.size());
  const std::size_t uncertain = uncertain_parameter_indices(ps).size();
  std::string out = fmt::format("\nparameters ({}, {} uncertain{})\n", ps.size(), uncertain,
                                model.sample_of.empty() ? "" : "; a sample of " + model.sample_of);
  for (const ModelParameter& p : ps) {
    std::string u;
    if (p.uncertainty.kind == UncertaintyKind::kRange) {
      u = fmt::format("range [{}, {}]", short_number(p.uncertainty.lower),
                      short_number(p.uncertainty.upper));
    } else if (p.uncertainty.kind == UncertaintyKind::kNormal) {
      u = fmt::format("sd {} (box [{}, {}])", format_exact(p.uncertainty.sd),
                      short_number(p.uncertainty.lower), short_number(p.uncertainty.upper));
    }
    std::string notes;
    if (std::isfinite(p.lower) || std::isfinite(p.upper)) {
      notes += fmt::format("  bounds [{}, {}]", short_number(p.lower), short_number(p.upper));
    }
    if (!p.free) notes += "  fixed";
    if (!p.unit.empty()) notes += "  [" + p.unit + "]";
    if (!p.description.empty()) notes += "  " + p.description;
    std::string row = fmt::format("  {:<{}}  {:>12}  {:<28}{}", p.name, width, format_exact(p.value), u, notes);
    row.erase(row.find_last_not_of(' ') + 1);
    out += row + "\n";
  }
  return out;
}

std::string info_json(const Model& model) {
  const StateSpace& sys = model.system;
  const PoleSummary summary = summarize_poles(sys);
  Json notes = Json::array();

  Json poles_json = Json::array();
  bool infinite_wn = false;
  for (const auto& p : summary.poles) {
    infinite_wn = infinite_wn || !std::isfinite(p.wn_rad_s);
    poles_json.push_back({{"re", p.value.real()},
                          {"im", p.value.imag()},
                          {"wn_rad_s", number_or_null(p.wn_rad_s)},
                          {"wn_hz", number_or_null(p.wn_rad_s / kTwoPi)},
                          {"zeta", number_or_null(p.zeta)}});
  }
  if (infinite_wn) {
    notes.push_back("a pole at z = 0 (a pure delay) has an infinite natural frequency: "
                    "wn_rad_s and wn_hz are null there");
  }
  if (!std::isfinite(summary.abscissa)) {
    notes.push_back(sys.num_states() == 0
                        ? "no states: spectral_abscissa is null"
                        : "every pole is at z = 0: the spectral abscissa is -infinity, "
                          "reported as null");
  }

  Json extra = Json::object();
  for (const auto& [key, value] : model.metadata.extra) extra[key] = value;
  Json out = {
      {"file", model.path},
      {"name", model.name},
      {"metadata",
       {{"vehicle", model.metadata.vehicle},
        {"condition", model.metadata.condition},
        {"source", model.metadata.source},
        {"description", model.metadata.description},
        {"extra", extra}}},
      {"sample_time", sys.sample_time()},
      {"continuous", !sys.is_discrete()},
      {"dims",
       {{"states", sys.num_states()}, {"inputs", sys.num_inputs()}, {"outputs", sys.num_outputs()}}},
      {"states", channels_json(sys.states(), model.state_descriptions)},
      {"inputs", channels_json(sys.inputs(), model.input_descriptions)},
      {"outputs", channels_json(sys.outputs(), model.output_descriptions)},
      {"parametric", model.parametric.has_value()},
      {"parameters", parameters_json(model)},
      {"sample_of", model.sample_of.empty() ? Json(nullptr) : Json(model.sample_of)},
      {"pole_plane", sys.is_discrete() ? "z" : "s"},
      {"poles", poles_json},
      {"stable", summary.stable},
      {"unstable_poles", summary.unstable_count},
      {"boundary_poles", summary.boundary_count},
      {"boundary_tolerance", summary.tolerance},
      {"spectral_abscissa", number_or_null(summary.abscissa)},
      {"notes", notes},
  };
  return out.dump(2) + "\n";
}

std::string channel_table(const char* title, const Channels& channels,
                          const std::vector<std::string>& descriptions) {
  std::size_t name_width = 4, unit_width = 0;
  for (const auto& c : channels) {
    name_width = std::max(name_width, c.name.size());
    unit_width = std::max(unit_width, c.unit.size() + 2);
  }
  std::string out = fmt::format("{} ({})\n", title, channels.size());
  for (std::size_t i = 0; i < channels.size(); ++i) {
    const std::string unit = channels[i].unit.empty() ? "" : "[" + channels[i].unit + "]";
    const std::string description = i < descriptions.size() ? descriptions[i] : "";
    out += fmt::format("  {:<{}}  {:<{}}  {}\n", channels[i].name, name_width, unit, unit_width,
                       description);
  }
  return out;
}

std::string info_text(const Model& model) {
  const StateSpace& sys = model.system;
  const ModelMetadata& md = model.metadata;
  std::string out = fmt::format("model        {}{}\n", model.name,
                                model.path.empty() ? "" : "  (" + model.path + ")");
  const auto line = [&out](const char* label, const std::string& value) {
    // A long label (an extra key) keeps a blank before its value.
    if (!value.empty()) out += fmt::format("{:<12} {}\n", label, value);
  };
  line("vehicle", md.vehicle);
  line("condition", md.condition);
  line("source", md.source);
  line("description", md.description);
  for (const auto& [key, value] : md.extra) line(("  " + key).c_str(), value);
  line("time", sys.is_discrete() ? fmt::format("discrete, sample time {} s",
                                               format_exact(sys.sample_time()))
                                 : std::string("continuous"));
  line("size", fmt::format("{} states, {} inputs, {} outputs", sys.num_states(), sys.num_inputs(),
                           sys.num_outputs()));
  out += "\n" + channel_table("inputs", sys.inputs(), model.input_descriptions);
  out += channel_table("outputs", sys.outputs(), model.output_descriptions);
  out += channel_table("states", sys.states(), model.state_descriptions);
  out += parameter_table(model);

  const PoleSummary summary = summarize_poles(sys);
  const char* plane = sys.is_discrete() ? "z" : "s";
  out += fmt::format("\npoles ({}, {}-plane{})\n", summary.poles.size(), plane,
                     sys.is_discrete() ? "; wn and zeta of the equivalent s = ln(z)/Ts" : "");
  out += fmt::format("  {:>28}  {:>12}  {:>10}  {:>9}\n", "pole", "wn (rad/s)", "wn (Hz)", "zeta");
  const auto& p = summary.poles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    std::string value;
    // A conjugate pair (adjacent: poles() sorts by wn, then imag) prints once.
    if (p[i].value.imag() < 0.0 && i + 1 < p.size() && p[i + 1].value == std::conj(p[i].value)) {
      value = fmt::format("{} ± {}j", short_number(p[i].value.real()),
                          short_number(p[i + 1].value.imag()));
      ++i;
    } else if (p[i].value.imag() != 0.0) {
      value = fmt::format("{} {} {}j", short_number(p[i].value.real()),
                          p[i].value.imag() < 0 ? "-" : "+",
                          short_number(std::abs(p[i].value.imag())));
    } else {
      value = short_number(p[i].value.real());
    }
    out += fmt::format("  {:>28}  {:>12}  {:>10}  {:>9}\n", value, short_number(p[i].wn_rad_s),
                       short_number(p[i].wn_rad_s / kTwoPi), short_number(p[i].zeta));
  }
  if (summary.stable) {
    out += fmt::format("\nstability    stable (largest real part {} 1/s)\n",
                       short_number(summary.abscissa));
  } else {
    std::vector<std::string> why;
    if (summary.unstable_count > 0) {
      why.push_back(fmt::format("{} unstable ({})", summary.unstable_count,
                                sys.is_discrete() ? "|z| > 1" : "Re s > 0"));
    }
    if (summary.boundary_count > 0) {
      why.push_back(fmt::format("{} on the boundary ({} to within round-off, {})",
                                summary.boundary_count, sys.is_discrete() ? "|z| = 1" : "Re s = 0",
                                short_number(summary.tolerance)));
    }
    out += fmt::format("\nstability    not stable: of {} poles, {}; largest real part {} 1/s\n",
                       p.size(), join(why), short_number(summary.abscissa));
  }
  return out;
}

// ---------------------------------------------------------------------------
// model freqresp

// Index of `name` among `channels` (the --from or --to flag), with a
// did-you-mean suggestion, or the list of valid names, when there is none.
int signal_index(const Model& model, const std::string& flag, const std::string& name,
                 const char* kind, const Channels& channels, const char* other_kind,
                 const Channels& others) {
  const std::vector<std::string> names = channel_names(channels);
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<int>(i);
  }
  for (const auto& other : others) {
    if (other.name == name) {
      throw InputError(fmt::format("{}: '{}' is an {} of model '{}', not an {}; its {}s are: {}",
                                   flag, name, other_kind, model.name, kind, kind, join(names)));
    }
  }
  const std::string suggestion = did_you_mean(name, names);
  throw InputError(fmt::format("{}: model '{}' has no {} '{}'{}", flag, model.name, kind, name,
                               suggestion.empty()
                                   ? fmt::format("; its {}s are: {}", kind, join(names))
                                   : suggestion));
}

struct ResponsePoint {
  double hz, mag_db, phase_deg, re, im;
};

// Phase unwrapped along the grid: each point takes the branch within 180 deg
// of the previous point's.
std::vector<ResponsePoint> response_points(const std::vector<double>& hz,
                                           const std::vector<Eigen::MatrixXcd>& g, int out_index,
                                           int in_index) {
  std::vector<ResponsePoint> points;
  points.reserve(hz.size());
  bool have_previous = false;
  double previous = 0.0;
  for (std::size_t k = 0; k < hz.size(); ++k) {
    const std::complex<double> value = g[k](out_index, in_index);
    const double magnitude = std::abs(value);
    double phase = std::numeric_limits<double>::quiet_NaN();  // undefined where G = 0 or not finite
    if (magnitude > 0.0 && std::isfinite(magnitude)) {
      phase = std::arg(value) * 180.0 / kPi;
      if (have_previous) phase -= 360.0 * std::round((phase - previous) / 360.0);
      previous = phase;
      have_previous = true;
    }
    points.push_back({hz[k], 20.0 * std::log10(magnitude), phase, value.real(), value.imag()});
  }
  return points;
}

std::string freqresp_csv(const std::vector<ResponsePoint>& points) {
  std::string out = "hz,mag_db,phase_deg,re,im\n";
  for (const auto& p : points) {
    out += fmt::format("{},{},{},{},{}\n", format_exact(p.hz), format_exact(p.mag_db),
                       format_exact(p.phase_deg), format_exact(p.re), format_exact(p.im));
  }
  return out;
}

// Why some values are null in JSON (and -inf/nan in CSV): said, not hidden.
std::vector<std::string> response_notes(const std::vector<ResponsePoint>& points) {
  int zero = 0, not_finite = 0;
  for (const auto& p : points) {
    if (!std::isfinite(p.re) || !std::isfinite(p.im)) {
      ++not_finite;
    } else if (p.re == 0.0 && p.im == 0.0) {
      ++zero;
    }
  }
  std::vector<std::string> notes;
  if (zero > 0) {
    notes.push_back(zero == static_cast<int>(points.size())
                        ? std::string("the input does not reach the output in this model (no path "
                                      "through A, B, C, D): the response is exactly zero, mag_db "
                                      "is -inf and phase_deg undefined")
                        : fmt::format("the response is exactly zero at {} of {} frequencies: "
                                      "mag_db is -inf and phase_deg undefined there",
                                      zero, points.size()));
  }
  if (not_finite > 0) {
    notes.push_back(fmt::format("the response is not finite at {} of {} frequencies (a pole on "
                                "the frequency axis)",
                                not_finite, points.size()));
  }
  return notes;
}

std::string freqresp_json(const Model& model, const std::string& from, const std::string& to,
                          const std::vector<ResponsePoint>& points) {
  const StateSpace& sys = model.system;
  Json list = Json::array();
  for (const auto& p : points) {
    list.push_back({{"hz", p.hz},
                    {"mag_db", number_or_null(p.mag_db)},
                    {"phase_deg", number_or_null(p.phase_deg)},
                    {"re", number_or_null(p.re)},
                    {"im", number_or_null(p.im)}});
  }
  Json notes = Json::array();
  for (const auto& note : response_notes(points)) notes.push_back(note + " (null in JSON)");
  Json doc = {{"file", model.path},
              {"model", model.name},
              {"from", from},
              {"from_unit", sys.inputs()[sys.input_index(from)].unit},
              {"to", to},
              {"to_unit", sys.outputs()[sys.output_index(to)].unit},
              {"sample_time", sys.sample_time()},
              {"points", list},
              {"notes", notes}};
  return doc.dump(2) + "\n";
}

struct InfoOptions {
  std::string file;
  bool json = false;
};

struct FreqrespOptions {
  std::string file;
  std::string from;
  std::string to;
  std::string hz;
  std::string output;
  bool json = false;
};

}  // namespace

void register_model_commands(CLI::App& app) {
  CLI::App* model = app.add_subcommand("model", "Inspect identified-model files (YAML or JSON)");
  model->require_subcommand(1);

  auto info = std::make_shared<InfoOptions>();
  CLI::App* info_cmd = model->add_subcommand(
      "info", "Name, metadata, dimensions, named I/O, poles (damping, natural frequency), stability");
  info_cmd->add_option("FILE", info->file, "Model file (.yaml or .json)")->required();
  info_cmd->add_flag("--json", info->json, "Print a JSON document instead of text");
  info_cmd->callback([info] {
    ProgressLine progress("model info");
    progress.stage("reading the model");
    const Model m = load_model_file(info->file);
    progress.stage(fmt::format("poles of {} states", m.system.num_states()));
    const std::string text = info->json ? info_json(m) : info_text(m);
    progress.finish();
    emit(text, "");
  });

  auto fr = std::make_shared<FreqrespOptions>();
  CLI::App* fr_cmd = model->add_subcommand(
      "freqresp", "Frequency response of one input-output channel, as CSV hz,mag_db,phase_deg,re,im");
  fr_cmd->add_option("FILE", fr->file, "Model file (.yaml or .json)")->required();
  fr_cmd->add_option("--from", fr->from, "Input name, e.g. dlat")->required();
  fr_cmd->add_option("--to", fr->to, "Output name, e.g. p")->required();
  fr_cmd
      ->add_option("--hz", fr->hz,
                   "Frequencies in Hz: F, F1,F2,... or F0:F1:N (N log-spaced points)")
      ->required();
  fr_cmd->add_option("-o,--output", fr->output, "Write to this file (atomically) instead of stdout");
  fr_cmd->add_flag("--json", fr->json, "Write a JSON document instead of CSV");
  fr_cmd->callback([fr] {
    // Flags first: a bad grid should not wait for a large model to load.
    const std::vector<double> hz = parse_frequency_grid(fr->hz, "--hz");
    check_output_directory(fr->output, "frequency response");
    ProgressLine progress("model freqresp");
    progress.stage("reading the model");
    const Model m = load_model_file(fr->file);
    const StateSpace& sys = m.system;
    const int in = signal_index(m, "--from", fr->from, "input", sys.inputs(), "output", sys.outputs());
    const int out = signal_index(m, "--to", fr->to, "output", sys.outputs(), "input", sys.inputs());
    // Only the one channel: the evaluator's per-frequency cost then is one solve.
    const StateSpace channel = sys.select_indices({in}, {out});
    std::vector<Eigen::MatrixXcd> g;
    if (structurally_zero(sys, in, out)) {
      g.assign(hz.size(), Eigen::MatrixXcd::Zero(1, 1));
    } else {
      progress.stage(fmt::format("reducing {} states", sys.num_states()));
      const FrequencyResponseEvaluator evaluator(channel);
      progress.stage(fmt::format("the response at {} frequencies", hz.size()));
      g = evaluator.evaluate(hz, FrequencyUnit::kHz);
    }
    progress.finish();
    const auto points = response_points(hz, g, 0, 0);
    if (fr->json) {
      emit(freqresp_json(m, fr->from, fr->to, points), fr->output);
    } else {
      emit(freqresp_csv(points), fr->output);
      for (const auto& note : response_notes(points)) fmt::print(stderr, "aerotune: note: {}\n", note);
    }
  });
}

}  // namespace aerotune::cli
