#include "aerotune/uncertainty/monte_carlo.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <variant>

#include "aerotune/architecture/analysis.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/goals/goal_context.hpp"
#include "aerotune/tune/tune.hpp"
#include "uncertainty/parallel.hpp"
#include "uncertainty/sampled_spec.hpp"

namespace aerotune {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The goals on one GoalContext over the sample's own architecture (the
// default evaluator would copy the architecture first): the same numbers.
class ContextGoals final : public GoalEvaluator {
 public:
  ContextGoals(GoalContext& context, const std::vector<const Goal*>& goals)
      : context_(context), goals_(goals) {}
  void evaluate(const Eigen::VectorXd&, bool gradient,
                std::vector<std::vector<GoalValue>>& out) override {
    out.resize(goals_.size());
    for (std::size_t g = 0; g < goals_.size(); ++g) goals_[g]->evaluate(context_, gradient, out[g]);
  }

 private:
  GoalContext& context_;
  const std::vector<const Goal*>& goals_;
};

// What the samples of one uncertain model share: the spec narrowed to that
// model (its goals, architecture and options), built once, and the
// frequency channels and time requests its goals make on the nominal model.
struct SampledModel {
  SampledModel(const TuningSpec& spec, int model)
      : sampled(spec, std::vector<SpecModel>{spec.models[model]}),
        analysis(analysis_options(sampled.spec())) {
    Architecture arch = build_architecture(sampled.spec());
    const std::vector<std::unique_ptr<Goal>> goals = make_spec_goals(sampled.spec(), arch);
    GoalContext context(arch, sampled.spec().goal_context);
    context.prepare();
    std::vector<GoalValue> values;
    for (const auto& g : goals) g->evaluate(context, false, values);
    for (int c = 0; c < context.num_frequency_channels(); ++c) {
      channels.push_back(context.frequency_channel_signals(c));
    }
    time_requests.resize(context.num_time_requests());
    for (int h = 0; h < context.num_time_requests(); ++h) {
      context.time_request_signals(h, time_requests[h].first, time_requests[h].second);
    }
    time_steps = context.union_steps();
  }
  // The channels and time requests of the goals, in the order they made
  // them, registered up front on each sample's context.
  void register_on(GoalContext& context) const {
    for (const auto& [input, output] : channels) context.frequency_channel(input, output);
    for (const auto& [inputs, outputs] : time_requests) context.time_request(inputs, outputs, time_steps);
  }
  uncertainty_detail::SampledSpec sampled;
  AnalysisOptions analysis;
  std::vector<std::pair<std::string, std::string>> channels;
  std::vector<std::pair<std::vector<std::string>, std::vector<std::string>>> time_requests;
  int time_steps = 0;
};

// One sample, computed from nothing but its inputs (so any thread gives
// the same bits): the numbers of evaluate_spec_goals and
// analyze_architecture on the spec with this model alone.
MonteCarloSample evaluate_sample(const TuningSpec& spec, const SampledModel& shared,
                                 const Eigen::VectorXd& parameters, int model, int index,
                                 const Eigen::VectorXd& values,
                                 const std::vector<std::string>& points,
                                 const std::vector<std::string>& axes) {
  MonteCarloSample out;
  out.index = index;
  out.model = model;
  out.values = values;
  const uncertainty_detail::SampledSpec& sampled = shared.sampled;
  Architecture arch = build_architecture(
      sampled.spec(), std::vector<SpecModel>{uncertainty_detail::model_at(spec, model, values)});
  arch.set_parameter_values(parameters);
  const std::vector<std::unique_ptr<Goal>> goals = make_spec_goals(sampled.spec(), arch);
  std::vector<const Goal*> pointers;
  for (const auto& g : goals) pointers.push_back(g.get());
  GoalContext context(arch, sampled.spec().goal_context);
  shared.register_on(context);
  context.prepare();
  ContextGoals evaluator(context, pointers);
  const GoalEvaluation e = evaluate_goal_reports(arch, pointers, evaluator, Eigen::VectorXd(),
                                                 sampled.spec().tuning.feasibility_tolerance);
  out.goal_values.assign(spec.goals.size(), kNaN);
  for (const GoalReport& r : e.goals) {
    const int g = sampled.spec_goal(r.goal);
    double& v = out.goal_values[g];
    v = std::isnan(v) ? r.value : std::max(v, r.value);
  }
  for (std::size_t g = 0; g < out.goal_values.size(); ++g) {
    const double v = out.goal_values[g];
    if (sampled.is_hard(static_cast<int>(g)) && !std::isnan(v) && v > out.worst_hard) {
      out.worst_hard = v;
      out.worst_hard_goal = static_cast<int>(g);
    }
  }
  const ArchitectureAnalysis a = analyze_architecture(arch, shared.analysis, context.grid_response());
  out.stable = !a.models.empty() && a.models[0].stable;
  out.disk_margin.assign(points.size(), kNaN);
  out.gain_margin_db.assign(points.size(), kNaN);
  out.phase_margin_deg.assign(points.size(), kNaN);
  for (const LoopAnalysis& l : a.loops) {
    const auto it = std::find(points.begin(), points.end(), l.point);
    if (it == points.end() || !l.valid) continue;
    const std::size_t p = static_cast<std::size_t>(it - points.begin());
    out.disk_margin[p] = l.margins.disk.alpha;
    out.gain_margin_db[p] = l.margins.classical.gain_margin_db;
    out.phase_margin_deg[p] = l.margins.classical.phase_margin_deg;
  }
  out.t90_s.assign(axes.size(), kNaN);
  out.overshoot_pct.assign(axes.size(), kNaN);
  out.peak_actuator.assign(axes.size(), kNaN);
  for (const StepAnalysis& s : a.steps) {
    const auto it = std::find(axes.begin(), axes.end(), s.axis);
    if (it == axes.end() || !s.valid) continue;
    const std::size_t i = static_cast<std::size_t>(it - axes.begin());
    out.t90_s[i] = s.metrics.t90_s;
    out.overshoot_pct[i] = s.metrics.overshoot_pct;
    out.peak_actuator[i] = s.metrics.peak_actuator;
  }
  return out;
}

double percentile(const std::vector<double>& sorted, double q) {
  // numpy's linear method: position q (n - 1) between order statistics.
  const double position = q * static_cast<double>(sorted.size() - 1);
  const std::size_t below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, sorted.size() - 1);
  const double fraction = position - static_cast<double>(below);
  if (fraction == 0.0 || sorted[above] == sorted[below]) return sorted[below];
  return sorted[below] + fraction * (sorted[above] - sorted[below]);
}

std::vector<Distribution> distributions(const std::vector<MonteCarloSample>& samples,
                                        std::size_t count,
                                        std::vector<double> MonteCarloSample::*member) {
  std::vector<Distribution> out;
  for (std::size_t i = 0; i < count; ++i) {
    std::vector<double> values;
    values.reserve(samples.size());
    for (const MonteCarloSample& s : samples) values.push_back((s.*member)[i]);
    out.push_back(distribution_of(std::move(values)));
  }
  return out;
}

}  // namespace

bool validate(const MonteCarloOptions& o, std::string* message) {
  std::string error;
  if (o.samples < 1) error = fmt::format("monte carlo: samples = {} violates samples >= 1", o.samples);
  if (o.threads < 0) error = fmt::format("monte carlo: threads = {} violates threads >= 0", o.threads);
  if (message) *message = error;
  return error.empty();
}

Distribution distribution_of(std::vector<double> values) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return std::isnan(v); }),
               values.end());
  Distribution d;
  d.count = static_cast<int>(values.size());
  if (values.empty()) return d;
  std::sort(values.begin(), values.end());
  d.min = values.front();
  d.max = values.back();
  d.p1 = percentile(values, 0.01);
  d.p5 = percentile(values, 0.05);
  d.p50 = percentile(values, 0.50);
  d.p95 = percentile(values, 0.95);
  d.p99 = percentile(values, 0.99);
  return d;
}

std::vector<int> uncertain_models(const TuningSpec& spec) {
  std::vector<int> out;
  for (std::size_t m = 0; m < spec.models.size(); ++m) {
    const SpecModel& sm = spec.models[m];
    if (sm.sample_index == 0 && sm.model.parametric &&
        !uncertain_parameter_indices(sm.model.parametric->parameters()).empty()) {
      out.push_back(static_cast<int>(m));
    }
  }
  if (out.empty()) {
    std::vector<std::string> names;
    for (const SpecModel& sm : spec.models) names.push_back(sm.name);
    throw InputError(fmt::format(
        "{}: no model of the spec has uncertain parameters (models: {}); a parametric model "
        "file gives a parameter a range, percent or sd (docs/model-format.md)",
        spec.path, fmt::join(names, ", ")));
  }
  return out;
}

MonteCarloResult run_monte_carlo(const TuningSpec& spec, const Eigen::VectorXd& parameters,
                                 const MonteCarloOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string message;
  if (!validate(options, &message)) throw InputError(message);
  const std::vector<int> models = uncertain_models(spec);

  MonteCarloResult result;
  result.points = spec.diagram.analysis_points;
  if (result.points.empty()) result.points = spec.diagram.plant_inputs;
  for (const AxisSpec& axis : spec.diagram.axes) result.axes.push_back(axis.name);

  // Every sample's parameter values first (cheap, in order), then the
  // expensive part in parallel.
  struct Job {
    int model, index;
    Eigen::VectorXd values;
  };
  std::vector<Job> jobs;
  for (std::size_t u = 0; u < models.size(); ++u) {
    const auto& ps = spec.models[models[u]].model.parametric->parameters();
    for (int k = 1; k <= options.samples; ++k) {
      const std::uint64_t stream = u * static_cast<std::uint64_t>(options.samples) + k;
      jobs.push_back({models[u], k, sample_parameter_values(ps, options.seed, stream)});
    }
  }
  std::vector<std::unique_ptr<SampledModel>> shared(spec.models.size());
  for (int m : models) shared[m] = std::make_unique<SampledModel>(spec, m);
  result.samples.resize(jobs.size());
  const auto after = [&](std::size_t done) {
    if (options.progress) options.progress(static_cast<int>(done), static_cast<int>(jobs.size()));
  };
  result.threads = uncertainty_detail::parallel_for(
      jobs.size(), options.threads,
      [&](std::size_t j) {
        result.samples[j] = evaluate_sample(spec, *shared[jobs[j].model], parameters,
                                            jobs[j].model, jobs[j].index,
                                            jobs[j].values, result.points, result.axes);
      },
      after);

  // Aggregates, in sample order.
  const std::vector<std::unique_ptr<Goal>> goals = make_spec_goals(spec, build_architecture(spec));
  for (std::size_t g = 0; g < spec.goals.size(); ++g) {
    MonteCarloGoal mg;
    mg.name = goals[g]->name();
    mg.kind = goals[g]->kind();
    mg.hard = goals[g]->hard();
    std::vector<double> values;
    double worst = -std::numeric_limits<double>::infinity();
    for (std::size_t s = 0; s < result.samples.size(); ++s) {
      const double v = result.samples[s].goal_values[g];
      values.push_back(v);
      if (std::isnan(v)) continue;
      ++mg.applied;
      if (v <= 1.0 + spec.tuning.feasibility_tolerance) ++mg.met;
      if (v > worst) {
        worst = v;
        mg.worst_sample = static_cast<int>(s);
      }
    }
    if (mg.applied > 0) mg.share_met = static_cast<double>(mg.met) / mg.applied;
    mg.values = distribution_of(std::move(values));
    result.goals.push_back(std::move(mg));
  }
  result.disk_margin = distributions(result.samples, result.points.size(), &MonteCarloSample::disk_margin);
  result.gain_margin_db = distributions(result.samples, result.points.size(), &MonteCarloSample::gain_margin_db);
  result.phase_margin_deg = distributions(result.samples, result.points.size(), &MonteCarloSample::phase_margin_deg);
  result.t90_s = distributions(result.samples, result.axes.size(), &MonteCarloSample::t90_s);
  result.overshoot_pct = distributions(result.samples, result.axes.size(), &MonteCarloSample::overshoot_pct);
  result.peak_actuator = distributions(result.samples, result.axes.size(), &MonteCarloSample::peak_actuator);
  double worst = -std::numeric_limits<double>::infinity();
  for (std::size_t s = 0; s < result.samples.size(); ++s) {
    const MonteCarloSample& sample = result.samples[s];
    result.unstable += sample.stable ? 0 : 1;
    if (sample.worst_hard > worst) {
      worst = sample.worst_hard;
      result.worst_sample = static_cast<int>(s);
    }
  }
  result.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace aerotune
