// aerotune fsf: the closed loop's step response with +-2 sigma bounds
// from a t,u,y record (frequency-sampling filters, generalised least
// squares), beside the designed response.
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

std::string number_text(double v, const char* unit) {
  return std::isfinite(v) ? fmt::format("{:.4g}{}", v, unit)
                          : std::string(std::isinf(v) ? "not reached in the record" : "undefined");
}

Json vector_json(const Eigen::VectorXd& v) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(number_or_null(v(i)));
  return a;
}

// A t,u,y record (header required; columns in any order, others ignored).
struct Record {
  Eigen::VectorXd t, u, y;
  int last_line = 0;  // line of the last data row (or of the header): for messages
};

Record read_tuy_csv(const std::string& path) {
  const CsvTable table = read_csv_table(path, {"t", "u", "y"}, "t");
  Record r;
  r.t = table.columns[0];
  r.u = table.columns[1];
  r.y = table.columns[2];
  r.last_line = table.rows() > 0 ? table.lines.back() : table.header_line;
  // The estimate sums products of samples over the record: a sample whose
  // square would overflow cannot be a measurement.
  constexpr double kLargest = 1e100;
  const char* names[] = {"u", "y"};
  const Eigen::VectorXd* columns[] = {&r.u, &r.y};
  for (int c = 0; c < 2; ++c) {
    for (Eigen::Index k = 0; k < columns[c]->size(); ++k) {
      if (std::abs((*columns[c])(k)) > kLargest) {
        throw InputError(fmt::format(
            "{}:{}: column '{}': {} is beyond any measurement (|value| <= {:g}); rescale the "
            "record",
            path, table.lines[static_cast<std::size_t>(k)], names[c], (*columns[c])(k), kLargest));
      }
    }
  }
  return r;
}

struct FsfCliOptions {
  std::string file;
  double dt = 0.0;
  double settling_s = 0.0;
  int n = 21;
  int ar_order = -1;
  int max_ar_order = 10;
  std::string criterion = "bic";
  int max_iterations = 50;
  bool discard_transient = false;
  std::string output;
  bool json = false;
  std::string design_model;
  std::string design_input;
  std::string design_output;
  SpecLoopRequest design_loop;  // --spec/--gains/--axis/--model
};

std::string step_csv(const FsfEstimate& est, const DesignedStep* design) {
  std::string out = design ? "t,step,lower,upper,designed\n" : "t,step,lower,upper\n";
  for (Eigen::Index m = 0; m < est.step.size(); ++m) {
    out += fmt::format("{},{},{},{}", format_exact(est.t(m)), format_exact(est.step(m)),
                       format_exact(est.lower(m)), format_exact(est.upper(m)));
    if (design) out += "," + format_exact(design->step(m));
    out += "\n";
  }
  return out;
}

Json metrics_json(const StepMetrics& m, const std::string& note) {
  Json j = {{"final_value", number_or_null(m.final_value)},
            {"rise_time_s", number_or_null(m.rise_time_s)},
            {"overshoot_percent", number_or_null(m.overshoot_pct)},
            {"peak_value", number_or_null(m.peak_value)},
            {"peak_time_s", number_or_null(m.peak_time_s)},
            {"settling_time_s", number_or_null(m.settling_time_s)}};
  std::string n = note;
  if (std::isinf(m.rise_time_s) || std::isinf(m.settling_time_s)) {
    n += (n.empty() ? "" : "; ") +
         std::string("a time that is not reached within the record is infinite (null)");
  }
  if (!n.empty()) j["note"] = n;
  return j;
}

std::string fsf_json(const FsfCliOptions& o, const Record& r, const FsfOptions& fo,
                     const FsfEstimate& est, const DesignedStep* design,
                     const SpecLoop* spec_loop) {
  const GlsResult& g = est.gls;
  Json theta_sigma = Json::array();
  for (Eigen::Index i = 0; i < g.theta.size(); ++i)
    theta_sigma.push_back(std::sqrt(std::max(0.0, g.covariance(i, i))));
  Json points = Json::array();
  for (const FsfFrequencyPoint& p : est.frequency_points) {
    const double phase_deg = p.phase_rad * 180.0 / kPi;
    const double phase_sigma_deg = p.phase_sigma_rad * 180.0 / kPi;
    points.push_back({{"index", p.index},
                      {"w_rad_s", p.w_rad_s},
                      {"hz", p.w_rad_s / (2.0 * kPi)},
                      {"re", p.value.real()},
                      {"im", p.value.imag()},
                      {"re_sigma", std::sqrt(std::max(0.0, p.covariance(0, 0)))},
                      {"im_sigma", std::sqrt(std::max(0.0, p.covariance(1, 1)))},
                      {"magnitude", p.magnitude},
                      {"magnitude_lower", p.magnitude - 2.0 * p.magnitude_sigma},
                      {"magnitude_upper", p.magnitude + 2.0 * p.magnitude_sigma},
                      {"phase_deg", phase_deg},
                      {"phase_lower_deg", number_or_null(phase_deg - 2.0 * phase_sigma_deg)},
                      {"phase_upper_deg", number_or_null(phase_deg + 2.0 * phase_sigma_deg)}});
  }
  Json doc = {
      {"file", o.file},
      {"samples", r.t.size()},
      {"sample_time", fo.sample_time},
      {"settling_samples", fo.settling_samples},
      {"num_frequencies", fo.num_frequencies},
      {"start", to_string(fo.start)},
      {"regression_rows", est.regression_rows},
      {"theta_layout", "[G(0), Re G(w_1), Im G(w_1), ..., Re G(w_m), Im G(w_m)]"},
      {"theta", vector_json(g.theta)},
      {"theta_sigma", theta_sigma},
      {"sigma", g.sigma},
      {"ar_order", g.summary.ar_order},
      {"ar", vector_json(g.ar)},
      {"criterion", fo.gls.ar_order < 0 ? Json(to_string(fo.gls.criterion)) : Json(nullptr)},
      {"iterations", g.summary.iterations},
      {"termination", to_string(g.summary.termination)},
      {"message", g.summary.message},
      {"ols", {{"theta", vector_json(g.ols_theta)}, {"sigma", g.ols_sigma}}},
      {"metrics", metrics_json(est.metrics, est.metrics_note)},
      {"frequency_points", points},
      {"step", {{"t", vector_json(est.t)},
                {"step", vector_json(est.step)},
                {"lower", vector_json(est.lower)},
                {"upper", vector_json(est.upper)}}}};
  if (design) {
    doc["step"]["designed"] = vector_json(design->step);
    doc["designed"] = spec_loop ? spec_loop_json(*spec_loop) : Json{{"model", o.design_model}};
    doc["designed"]["dc_gain"] = number_or_null(design->dc_gain);
    doc["designed"]["metrics"] = metrics_json(design->metrics, design->note);
    if (!std::isfinite(design->dc_gain)) doc["designed"]["note"] = "dc_gain is infinite (null)";
  }
  return doc.dump(2) + "\n";
}

std::string fsf_text(const FsfOptions& fo, const FsfEstimate& est, const DesignedStep* design) {
  const GlsResult& g = est.gls;
  std::string out = fmt::format(
      "FSF estimate: N = {} samples ({} s), n = {} frequencies up to {:.4g} rad/s\n",
      fo.settling_samples, fo.settling_samples * fo.sample_time, fo.num_frequencies,
      est.frequency_points.back().w_rad_s);
  out += fmt::format("noise model: AR order {}, sigma {:.4g}; {}\n", g.summary.ar_order, g.sigma,
                     g.summary.message);
  auto metrics_line = [](const char* what, const StepMetrics& m, const std::string& note) {
    std::string s = fmt::format("{}: final {}, rise {}, overshoot {}, settling {}", what,
                                number_text(m.final_value, ""), number_text(m.rise_time_s, " s"),
                                number_text(m.overshoot_pct, " %"),
                                number_text(m.settling_time_s, " s"));
    if (!note.empty()) s += " (" + note + ")";
    return s + "\n";
  };
  out += metrics_line("estimate", est.metrics, est.metrics_note);
  const double s0 = std::sqrt(std::max(0.0, g.covariance(0, 0)));
  out += fmt::format("G(0) = {:.4g} +- {:.2g} (2 sigma)\n", g.theta(0), 2.0 * s0);
  if (design) out += metrics_line("designed", design->metrics, design->note);
  return out;
}

void run_fsf(const FsfCliOptions& o) {
  check_output_directory(o.output, "step response");
  if (!(o.dt > 0.0) || !std::isfinite(o.dt)) {
    throw InputError(fmt::format("--dt {}: must be finite and > 0 s", o.dt));
  }
  if (!(o.settling_s > 0.0) || !std::isfinite(o.settling_s)) {
    throw InputError(fmt::format("--settling-s {}: must be finite and > 0 s", o.settling_s));
  }
  FsfOptions fo;
  fo.sample_time = o.dt;
  fo.settling_samples = static_cast<int>(std::llround(o.settling_s / o.dt));
  fo.num_frequencies = o.n;
  fo.gls.ar_order = o.ar_order;
  fo.gls.max_ar_order = o.max_ar_order;
  fo.gls.max_iterations = o.max_iterations;
  if (o.criterion == "aic") fo.gls.criterion = InformationCriterion::kAic;
  else if (o.criterion == "bic") fo.gls.criterion = InformationCriterion::kBic;
  else {
    throw InputError(fmt::format("--criterion {}: must be aic or bic{}", o.criterion,
                                 did_you_mean(o.criterion, {"aic", "bic"})));
  }
  fo.start = o.discard_transient ? FsfStartCondition::kDiscardTransient
                                 : FsfStartCondition::kAtRest;
  try {
    fo.validate();
  } catch (const InputError& e) {
    throw InputError(fmt::format("--settling-s {} / --dt {} / --n {}: {}", o.settling_s, o.dt, o.n,
                                 e.what()));
  }
  const SpecLoopRequest& dl = o.design_loop;
  if (dl.spec.empty() && !(dl.gains.empty() && dl.axis.empty() && dl.model.empty())) {
    throw InputError("--gains, --axis and --model name a loop of --spec: give --spec too");
  }
  if (!dl.spec.empty() && !o.design_model.empty()) {
    throw InputError("--spec and --design-model both give a design: give one");
  }
  // The design loads before the record is estimated: a bad file fails fast.
  std::unique_ptr<Model> design_model;
  if (!o.design_model.empty()) design_model = std::make_unique<Model>(load_model_file(o.design_model));
  std::unique_ptr<SpecLoop> spec_loop;
  if (!dl.spec.empty()) {
    spec_loop = std::make_unique<SpecLoop>(load_spec_loop(dl));
    require_sample_time(*spec_loop, o.dt);
  }

  const Record r = read_tuy_csv(o.file);
  if (r.t.size() < fo.min_samples()) {
    throw InputError(fmt::format(
        "{}:{}: the record ends after {} samples; N = {} (settling {} s at dt {} s) with n = {} "
        "needs at least {}", o.file, r.last_line, r.t.size(), fo.settling_samples, o.settling_s,
        o.dt, o.n, fo.min_samples()));
  }
  // The estimate assumes uniform sampling at --dt.
  const double mean_dt = (r.t(r.t.size() - 1) - r.t(0)) / static_cast<double>(r.t.size() - 1);
  if (std::abs(mean_dt - o.dt) > 0.01 * o.dt) {
    throw InputError(fmt::format("{}: the t column advances {} s per sample on average, --dt is {} s",
                                 o.file, format_exact(mean_dt), format_exact(o.dt)));
  }
  const FsfEstimate est = estimate_step_response(r.u, r.y, fo);
  if (!est.step.allFinite() || !est.lower.allFinite() || !est.upper.allFinite()) {
    throw NumericalError(fmt::format("{}: the estimate is not finite (the record's regressors are "
                                     "singular for n = {}); nothing is written",
                                     o.file, o.n));
  }
  std::unique_ptr<DesignedStep> design;
  if (design_model) {
    const StateSpace& sys = design_model->system;
    const int in = channel_index(sys, "--design-input", o.design_input, true, o.design_model);
    const int out = channel_index(sys, "--design-output", o.design_output, false, o.design_model);
    design = std::make_unique<DesignedStep>(designed_step_response(
        sys, in, out, o.dt, static_cast<int>(est.step.size()), fo.metrics));
  } else if (spec_loop) {
    design = std::make_unique<DesignedStep>(designed_step_response(
        spec_loop->system, 0, 0, o.dt, static_cast<int>(est.step.size()), fo.metrics));
  }
  if (!o.output.empty()) {
    write_file_atomically(o.output, step_csv(est, design.get()));
    write_file_atomically("-", o.json ? fsf_json(o, r, fo, est, design.get(), spec_loop.get())
                                      : fsf_text(fo, est, design.get()));
  } else {
    write_file_atomically("-", o.json ? fsf_json(o, r, fo, est, design.get(), spec_loop.get())
                                      : step_csv(est, design.get()));
  }
}

}  // namespace

void register_fsf_command(CLI::App& app) {
  auto fo = std::make_shared<FsfCliOptions>();
  CLI::App* fsf = app.add_subcommand(
      "fsf", "Closed-loop step response with +-2 sigma bounds from a t,u,y record (FSF + GLS)");
  fsf->add_option("FILE", fo->file, "CSV with header t,u,y (u: set point, y: measured output)")
      ->required();
  fsf->add_option("--dt", fo->dt, "Sample time of the record (s)")->required();
  fsf->add_option("--settling-s", fo->settling_s,
                  "Settling time of the loop (s): N = settling / dt samples")
      ->required();
  fsf->add_option("--n", fo->n, "Kept frequencies n (odd, <= N): G(0) and (n-1)/2 harmonics")
      ->capture_default_str();
  fsf->add_option("--ar-order", fo->ar_order,
                  "AR order of the noise model; -1 = chosen by --criterion")
      ->capture_default_str();
  fsf->add_option("--max-ar-order", fo->max_ar_order, "Largest AR order the criterion may choose")
      ->capture_default_str();
  fsf->add_option("--criterion", fo->criterion, "Order criterion: aic or bic")
      ->capture_default_str();
  fsf->add_option("--max-iterations", fo->max_iterations, "Cap on GLS passes")
      ->capture_default_str();
  fsf->add_flag("--discard-transient", fo->discard_transient,
                "Do not assume the loop was at rest before the record (uses M - N + 1 rows)");
  fsf->add_option("-o,--output", fo->output,
                  "Write the CSV t,step,lower,upper[,designed] here (atomically); the summary "
                  "then goes to stdout");
  fsf->add_flag("--json", fo->json, "Summary (theta, sigma, AR order, metrics, frequency points) "
                                    "as JSON");
  fsf->add_option("--design-model", fo->design_model,
                  "Closed-loop model file (set point -> output): adds its step response as "
                  "column 'designed'");
  fsf->add_option("--design-input", fo->design_input, "Set-point input of --design-model");
  fsf->add_option("--design-output", fo->design_output, "Controlled output of --design-model");
  fsf->add_option("--spec", fo->design_loop.spec,
                  "Tuning spec: adds the step response of its loop --axis (command -> controlled "
                  "variable, every loop closed) as column 'designed'");
  fsf->add_option("--gains", fo->design_loop.gains,
                  "Gains file for --spec (default: the spec's start values)");
  fsf->add_option("--axis", fo->design_loop.axis, "Loop (axis) of --spec, e.g. roll");
  fsf->add_option("--model", fo->design_loop.model, "Model of --spec (default: its first)");
  fsf->callback([fo] { run_fsf(*fo); });
}

}  // namespace aerotune::cli
