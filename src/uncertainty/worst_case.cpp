#include "aerotune/uncertainty/worst_case.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <variant>

#include "aerotune/core/error.hpp"
#include "aerotune/core/random.hpp"
#include "uncertainty/parallel.hpp"
#include "uncertainty/sampled_spec.hpp"

namespace aerotune {

namespace {

using uncertainty_detail::SampledSpec;

// The box of one model's uncertain parameters, scaled to y in [0, 1]^p.
struct Box {
  std::vector<int> indices;  // uncertain parameters
  Eigen::VectorXd lower, upper;
  Eigen::VectorXd base;      // every parameter's value

  Eigen::VectorXd values(const std::vector<double>& y) const {
    Eigen::VectorXd v = base;
    for (std::size_t i = 0; i < indices.size(); ++i) {
      const double t = std::clamp(y[i], 0.0, 1.0);
      v[indices[i]] = lower[i] + t * (upper[i] - lower[i]);
    }
    return v;
  }
};

Box box_of(const TuningSpec& spec, int model) {
  const ParametricStateSpace& p = *spec.models[model].model.parametric;
  Box b;
  b.indices = uncertain_parameter_indices(p.parameters());
  b.base = p.values();
  const int n = static_cast<int>(b.indices.size());
  b.lower.resize(n);
  b.upper.resize(n);
  for (int i = 0; i < n; ++i) {
    const ParameterUncertainty& u = p.parameters()[b.indices[i]].uncertainty;
    b.lower[i] = u.lower;
    b.upper[i] = u.upper;
  }
  return b;
}

// Start points in y: the vertices (bit i of k: parameter i at its upper
// end), then seeded uniform points.
std::vector<std::vector<double>> start_points(int p, const WorstCaseOptions& o) {
  std::vector<std::vector<double>> out;
  if (p <= o.max_vertex_parameters) {
    for (std::uint64_t k = 0; k < (std::uint64_t{1} << p); ++k) {
      std::vector<double> y(p);
      for (int i = 0; i < p; ++i) y[i] = (k >> i) & 1 ? 1.0 : 0.0;
      out.push_back(std::move(y));
    }
  }
  for (int r = 0; r < o.random_points; ++r) {
    std::mt19937_64 g = stream_generator(o.seed, static_cast<std::uint64_t>(r));
    std::vector<double> y(p);
    for (int i = 0; i < p; ++i) y[i] = uniform01(g);
    out.push_back(std::move(y));
  }
  return out;
}

const GoalCommon& common_of(const GoalConfig& config) {
  return std::visit([](const auto& c) -> const GoalCommon& { return c.common; }, config);
}

// One local maximisation of the worst hard value from y0.
struct LocalSearch {
  std::vector<double> y;
  double value = -std::numeric_limits<double>::infinity();
  int evaluations = 0;
};

}  // namespace

bool validate(const WorstCaseOptions& o, std::string* message) {
  std::string error;
  const auto fail = [&](const std::string& what) {
    if (error.empty()) error = "worst-case options: " + what;
  };
  if (o.max_rounds < 1) fail(fmt::format("max_rounds = {} violates max_rounds >= 1", o.max_rounds));
  if (!(o.violation_tolerance > 0.0)) fail("violation_tolerance must be > 0");
  if (o.random_points < 0) fail("random_points must be >= 0");
  if (o.local_searches < 1) fail("local_searches must be >= 1");
  if (o.search_evaluations < 2) fail("search_evaluations must be >= 2");
  if (!(o.gradient_step > 0.0 && o.gradient_step < 0.5)) fail("gradient_step must lie in (0, 0.5)");
  if (o.max_vertex_parameters < 0 || o.max_vertex_parameters > 16) {
    fail("max_vertex_parameters must lie in [0, 16]");
  }
  if (o.threads < 0) fail("threads must be >= 0");
  if (message) *message = error;
  return error.empty();
}

std::vector<int> worst_case_models(const TuningSpec& spec) {
  std::vector<int> out;
  for (std::size_t m = 0; m < spec.models.size(); ++m) {
    if (spec.models[m].worst_case) out.push_back(static_cast<int>(m));
  }
  return out;
}

double worst_hard_value(const TuningSpec& spec, int model, const Eigen::VectorXd& values,
                        const Eigen::VectorXd& parameters, std::string* goal) {
  const SampledSpec sampled(spec, model, values);
  Architecture arch = build_architecture(sampled.spec());
  arch.set_parameter_values(parameters);
  const auto goals = make_spec_goals(sampled.spec(), arch);
  const GoalEvaluation e = evaluate_spec_goals(sampled.spec(), arch, goals);
  if (e.worst_hard < 0) return -std::numeric_limits<double>::infinity();
  const GoalReport& worst = e.goals[e.worst_hard];
  if (goal) *goal = worst.name;
  // A non-finite value (an unstable loop's step) is as bad as it gets.
  return std::isnan(worst.value) ? std::numeric_limits<double>::infinity() : worst.value;
}

WorstCasePoint search_worst_case(const TuningSpec& spec, int model,
                                 const Eigen::VectorXd& parameters,
                                 const WorstCaseOptions& options) {
  std::string message;
  if (!validate(options, &message)) throw InputError(message);
  const Box box = box_of(spec, model);
  const int p = static_cast<int>(box.indices.size());
  const auto f = [&](const std::vector<double>& y) {
    return worst_hard_value(spec, model, box.values(y), parameters);
  };

  const std::vector<std::vector<double>> starts = start_points(p, options);
  std::vector<double> start_values(starts.size());
  uncertainty_detail::parallel_for(starts.size(), options.threads,
                                   [&](std::size_t k) { start_values[k] = f(starts[k]); });
  std::vector<std::size_t> order(starts.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return start_values[a] > start_values[b]; });

  const std::size_t searches = std::min<std::size_t>(options.local_searches, order.size());
  std::vector<LocalSearch> local(searches);
  uncertainty_detail::parallel_for(searches, options.threads, [&](std::size_t s) {
    LocalSearch& r = local[s];
    r.y = starts[order[s]];
    r.value = start_values[order[s]];
    if (!std::isfinite(r.value)) return;  // unstable there: nothing is worse
    const double h = options.gradient_step;
    const auto objective = [&](const std::vector<double>& y, std::vector<double>& grad) {
      const double v = f(y);
      ++r.evaluations;
      if (std::isfinite(v) && v > r.value) {
        r.value = v;
        r.y = y;
      }
      if (!grad.empty()) {
        // Central differences, one-sided at a face of the box.
        for (int i = 0; i < p; ++i) {
          std::vector<double> up = y, down = y;
          up[i] = std::min(1.0, y[i] + h);
          down[i] = std::max(0.0, y[i] - h);
          const double fu = f(up), fd = f(down);
          r.evaluations += 2;
          grad[i] = (std::isfinite(fu) && std::isfinite(fd)) ? (fu - fd) / (up[i] - down[i]) : 0.0;
        }
      }
      return std::isfinite(v) ? v : 1e300;
    };
    nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(p));
    opt.set_lower_bounds(std::vector<double>(p, 0.0));
    opt.set_upper_bounds(std::vector<double>(p, 1.0));
    opt.set_maxeval(options.search_evaluations);
    opt.set_xtol_abs(1e-6);
    opt.set_ftol_rel(1e-8);
    using Objective = decltype(objective);
    opt.set_max_objective(
        [](const std::vector<double>& y, std::vector<double>& grad, void* data) {
          return (*static_cast<const Objective*>(data))(y, grad);
        },
        const_cast<void*>(static_cast<const void*>(&objective)));
    std::vector<double> y = r.y;
    double best = 0.0;
    try {
      opt.optimize(y, best);
    } catch (const std::exception&) {
      // NLopt's roundoff-limited and other stops: the best point seen is
      // kept in r either way; a goal's own error surfaces through f.
    }
  });

  WorstCasePoint worst;
  worst.model = model;
  double best = -std::numeric_limits<double>::infinity();
  std::vector<double> best_y;
  for (std::size_t k = 0; k < starts.size(); ++k) {
    if (start_values[k] > best) {
      best = start_values[k];
      best_y = starts[k];
    }
  }
  worst.evaluations = static_cast<int>(starts.size());
  for (const LocalSearch& r : local) {
    worst.evaluations += r.evaluations;
    if (r.value > best) {
      best = r.value;
      best_y = r.y;
    }
  }
  worst.values = box.values(best_y);
  worst.hard = worst_hard_value(spec, model, worst.values, parameters, &worst.goal);
  return worst;
}

TuningSpec with_models(const TuningSpec& spec, const std::vector<SpecModel>& added) {
  TuningSpec out;
  static_cast<SpecFile&>(out) = static_cast<const SpecFile&>(spec);
  out.tuning = spec.tuning;
  out.goal_context = spec.goal_context;
  out.goals = spec.goals;
  for (const SpecModel& m : added) out.models.push_back(m);
  // A goal restricted to a model applies to the worst points found on it.
  for (GoalConfig& config : out.goals) {
    std::vector<std::string> names = common_of(config).models;
    if (names.empty()) continue;
    for (const SpecModel& m : added) {
      const std::string base = m.name.substr(0, m.name.rfind("-worst-"));
      if (std::find(names.begin(), names.end(), base) != names.end()) names.push_back(m.name);
    }
    std::visit([&](auto& c) { c.common.models = names; }, config);
  }
  return out;
}

WorstCaseResult tune_worst_case(const TuningSpec& spec, const TuneOptions& tune_options,
                                const WorstCaseOptions& options,
                                const std::function<void(const WorstCaseRound&)>& round_done) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string message;
  if (!validate(options, &message)) throw InputError(message);
  const std::vector<int> searched = worst_case_models(spec);
  if (searched.empty()) {
    throw InputError(fmt::format("{}: no model of the spec has uncertainty: worst-case", spec.path));
  }
  WorstCaseResult out;
  Eigen::VectorXd start = build_architecture(spec).parameter_values();
  for (int round = 1; round <= options.max_rounds; ++round) {
    const TuningSpec set = with_models(spec, out.added);
    Architecture arch = build_architecture(set);
    arch.set_parameter_values(start);  // start 0: the last round's design
    const auto goals = make_spec_goals(set, arch);
    out.result = tune(arch, goals, tune_options, set.goal_context);
    WorstCaseRound r;
    r.summary = out.result.summary;
    r.models = static_cast<int>(set.models.size());
    for (const int m : searched) {
      WorstCasePoint w = search_worst_case(spec, m, out.result.parameters, options);
      if (r.worst.model < 0 || w.hard > r.worst.hard) r.worst = std::move(w);
    }
    r.added = r.worst.hard > 1.0 + options.violation_tolerance && round < options.max_rounds;
    out.converged = r.worst.hard <= 1.0 + options.violation_tolerance;
    if (r.added) {
      SpecModel m = uncertainty_detail::model_at(spec, r.worst.model, r.worst.values);
      m.name = fmt::format("{}-worst-{}", spec.models[r.worst.model].name, round);
      m.model.name = m.name;
      m.worst_case = false;
      out.added.push_back(std::move(m));
    }
    start = out.result.parameters;
    out.rounds.push_back(r);
    if (round_done) round_done(out.rounds.back());
    if (!r.added) break;
  }
  out.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace aerotune
