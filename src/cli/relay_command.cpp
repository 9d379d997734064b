// aerotune relay: a simulated relay-feedback experiment on a closed loop
// (a closed-loop model file, or an axis of a tuned spec), with the
// describing-function prediction of its oscillations.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/ident/design_comparison.hpp"
#include "aerotune/ident/fsf_estimate.hpp"
#include "aerotune/ident/relay.hpp"
#include "aerotune/lti/discretize.hpp"
#include "aerotune/io/csv_table.hpp"
#include "aerotune/io/model_file.hpp"
#include "aerotune/core/suggest.hpp"
#include "cli/commands.hpp"
#include "cli/format.hpp"
#include "cli/output.hpp"
#include "cli/spec_loop.hpp"

namespace aerotune::cli {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, sep)) out.push_back(trim(field));
  if (!line.empty() && line.back() == sep) out.push_back("");
  return out;
}

struct RelayCliOptions {
  std::string model;  // model file or tuning spec
  std::string gains;  // spec form: --gains, --axis, --model
  std::string axis;
  std::string spec_model;
  std::string input;
  std::string output;
  std::string disturbance_input;
  double d = 0.3;
  double eps = 0.1;
  double integrator_eps = 0.0;
  double duration = 20.0;
  double dt = 0.01;
  int delay = 1;
  double noise_std = 0.0;
  double disturbance_std = 0.0;
  double disturbance_pole = 0.9;
  std::uint64_t seed = 1;
  std::string schedule = "relay:5,integrator:5";
  std::string out_file;
  bool json = false;
};

std::vector<RelaySegment> parse_schedule(const std::string& text) {
  std::vector<RelaySegment> out;
  for (const std::string& item : split(text, ',')) {
    const auto colon = item.find(':');
    const std::string path = trim(item.substr(0, colon));
    RelaySegment seg;
    if (path == "relay") seg.path = RelayPath::kRelay;
    else if (path == "integrator") seg.path = RelayPath::kIntegratorRelay;
    else {
      throw InputError(fmt::format("--schedule: '{}': path must be relay or integrator{}", item,
                                   did_you_mean(path, {"relay", "integrator"})));
    }
    if (colon == std::string::npos) {
      throw InputError(fmt::format("--schedule: '{}': expected PATH:SECONDS, e.g. relay:5", item));
    }
    const std::string secs = trim(item.substr(colon + 1));
    char* end = nullptr;
    seg.duration_s = std::strtod(secs.c_str(), &end);
    if (secs.empty() || end != secs.c_str() + secs.size() || !(seg.duration_s > 0.0) ||
        !std::isfinite(seg.duration_s)) {
      throw InputError(
          fmt::format("--schedule: '{}': duration '{}' must be a number of seconds > 0", item, secs));
    }
    out.push_back(seg);
  }
  if (out.empty()) throw InputError("--schedule: empty; expected e.g. relay:5,integrator:5");
  return out;
}

Json segment_json(const RelayOscillation& s) {
  Json j = {{"path", to_string(s.path)}, {"start_s", s.start_s}, {"end_s", s.end_s}};
  if (s.observed) {
    j["observed"] = {{"frequency_rad_s", s.frequency_rad_s},
                     {"amplitude", s.amplitude},
                     {"offset", s.offset},
                     {"periods", s.periods}};
  } else {
    j["observed"] = nullptr;
    j["observed_note"] = s.note;
  }
  if (s.predicted.exists) {
    j["predicted"] = {{"frequency_rad_s", s.predicted.frequency_rad_s},
                      {"amplitude", s.predicted.output_amplitude},
                      {"relay_input_amplitude", s.predicted.relay_input_amplitude}};
  } else {
    j["predicted"] = nullptr;
    j["predicted_note"] = s.predicted.note;
  }
  return j;
}

void run_relay(const RelayCliOptions& o, bool dt_given) {
  check_output_directory(o.out_file, "relay record");
  RelayOptions ro;
  ro.amplitude = o.d;
  ro.hysteresis = o.eps;
  ro.integrator_hysteresis = o.integrator_eps;
  ro.duration_s = o.duration;
  ro.decision_delay_samples = o.delay;
  ro.noise_std = o.noise_std;
  ro.disturbance_std = o.disturbance_std;
  ro.disturbance_pole = o.disturbance_pole;
  ro.seed = o.seed;
  ro.schedule = parse_schedule(o.schedule);
  ro.validate();
  if (!(o.dt > 0.0) || !std::isfinite(o.dt)) {
    throw InputError(fmt::format("--dt {}: must be finite and > 0 s", o.dt));
  }
  const bool spec_form = !o.gains.empty() || !o.axis.empty() || !o.spec_model.empty() ||
                         is_tuning_spec_file(o.model);
  Model m;
  StateSpace loop;
  RelayChannels ch;
  std::unique_ptr<SpecLoop> spec_loop;
  if (spec_form) {
    if (!o.input.empty() || !o.output.empty()) {
      throw InputError(fmt::format("--input/--output name model channels; {} is a tuning spec, "
                                   "whose loop --axis fixes the set point and output",
                                   o.model));
    }
    SpecLoopRequest request{o.model, o.gains, o.axis, o.spec_model, {}, "--disturbance-input"};
    if (!o.disturbance_input.empty()) request.extra_inputs.push_back(o.disturbance_input);
    spec_loop = std::make_unique<SpecLoop>(load_spec_loop(request));
    m.name = spec_loop->description();
    loop = spec_loop->system;
    if (dt_given) require_sample_time(*spec_loop, o.dt);
    if (!o.disturbance_input.empty()) ch.disturbance_input = 1;
  } else {
    m = load_model_file(o.model);
    loop = m.system;
    if (!loop.is_discrete()) {
      loop = discretize(loop, o.dt);
    } else if (dt_given && std::abs(loop.sample_time() - o.dt) > 1e-9 * o.dt) {
      throw InputError(fmt::format("--dt {}: model '{}' is discrete with sample time {} s", o.dt,
                                   m.name, loop.sample_time()));
    }
    ch.setpoint_input = channel_index(loop, "--input", o.input, true, o.model);
    ch.output = channel_index(loop, "--output", o.output, false, o.model);
    if (!o.disturbance_input.empty()) {
      ch.disturbance_input =
          channel_index(loop, "--disturbance-input", o.disturbance_input, true, o.model);
    }
  }
  const RelayExperiment e = run_relay_experiment(loop, ch, ro);
  std::string csv = "t,u,y\n";
  for (Eigen::Index k = 0; k < e.t.size(); ++k) {
    csv += fmt::format("{},{},{}\n", format_exact(e.t(k)), format_exact(e.u(k)),
                       format_exact(e.y(k)));
  }
  std::string report;
  if (o.json) {
    Json segs = Json::array();
    for (const auto& s : e.segments) segs.push_back(segment_json(s));
    Json doc = spec_loop ? spec_loop_json(*spec_loop) : Json{{"model", m.name}};
    doc.update({{"input", loop.inputs()[static_cast<std::size_t>(ch.setpoint_input)].name},
                {"output", loop.outputs()[static_cast<std::size_t>(ch.output)].name},
                {"sample_time", loop.sample_time()},
                {"samples", e.t.size()},
                {"seed", o.seed},
                {"segments", segs}});
    report = doc.dump(2) + "\n";
  } else {
    report = fmt::format("relay experiment on '{}': {} samples at {} s\n", m.name, e.t.size(),
                         loop.sample_time());
    for (const auto& s : e.segments) {
      report += fmt::format("  {:10s} {:6.2f}-{:6.2f} s: ", to_string(s.path), s.start_s, s.end_s);
      report += s.observed ? fmt::format("observed {:.4g} rad/s, amplitude {:.4g}",
                                         s.frequency_rad_s, s.amplitude)
                           : fmt::format("not observed ({})", s.note);
      report += s.predicted.exists
                    ? fmt::format("; describing function {:.4g} rad/s, amplitude {:.4g}\n",
                                  s.predicted.frequency_rad_s, s.predicted.output_amplitude)
                    : fmt::format("; describing function: {}\n", s.predicted.note);
    }
  }
  if (o.out_file.empty()) {
    write_file_atomically("-", csv);
    std::fputs(report.c_str(), stderr);
  } else {
    write_file_atomically(o.out_file, csv);
    write_file_atomically("-", report);
  }
}

}  // namespace

void register_relay_command(CLI::App& app) {
  auto ro = std::make_shared<RelayCliOptions>();
  CLI::App* relay = app.add_subcommand(
      "relay", "Relay-feedback experiment in simulation on a closed-loop model; writes t,u,y CSV");
  relay->add_option("MODEL", ro->model,
                    "Closed-loop model file (set point -> output), or a tuning spec (then "
                    "--axis names the loop, closed with --gains)")
      ->required();
  relay->add_option("--gains", ro->gains,
                    "Spec form: gains file (default: the spec's start values)");
  relay->add_option("--axis", ro->axis,
                    "Spec form: the loop (axis) whose command the relay drives, e.g. roll");
  relay->add_option("--model", ro->spec_model, "Spec form: model (default: the spec's first)");
  relay->add_option("--input", ro->input,
                    "Model form: set-point input the relay drives (needed if several)");
  relay->add_option("--output", ro->output, "Model form: measured output (needed if several)");
  relay->add_option("--d", ro->d, "Relay amplitude d (set-point units)")->capture_default_str();
  relay->add_option("--eps", ro->eps, "Relay hysteresis eps (output units)")
      ->capture_default_str();
  relay->add_option("--integrator-eps", ro->integrator_eps,
                    "Hysteresis of the relay after the integrator (output units x s)")
      ->capture_default_str();
  relay->add_option("--duration", ro->duration, "Record length (s)")->capture_default_str();
  CLI::Option* dt_opt =
      relay->add_option("--dt", ro->dt, "Sample time for a continuous model (ZOH), s")
          ->capture_default_str();
  relay->add_option("--delay", ro->delay, "Samples between a measurement and the relay decision")
      ->capture_default_str();
  relay->add_option("--schedule", ro->schedule,
                    "Segments PATH:SECONDS (PATH relay or integrator), cycled")
      ->capture_default_str();
  relay->add_option("--noise-std", ro->noise_std, "White measurement noise std")
      ->capture_default_str();
  relay->add_option("--disturbance-std", ro->disturbance_std, "AR(1) disturbance stationary std")
      ->capture_default_str();
  relay->add_option("--disturbance-pole", ro->disturbance_pole, "AR(1) disturbance pole a, |a| < 1")
      ->capture_default_str();
  relay->add_option("--disturbance-input", ro->disturbance_input,
                    "Feed the disturbance to this model input (spec form: this signal, e.g. the "
                    "plant input dlat) instead of adding it to y");
  relay->add_option("--seed", ro->seed, "Seed of the noise streams")->capture_default_str();
  relay->add_option("-o,--output-file", ro->out_file,
                    "Write the CSV here (atomically); the oscillation report then goes to stdout");
  relay->add_flag("--json", ro->json, "Oscillation report as JSON");
  relay->callback([ro, dt_opt] { run_relay(*ro, dt_opt->count() > 0); });
}

}  // namespace aerotune::cli
