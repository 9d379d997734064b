#include "aerotune/tune/tune.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <thread>

#include "aerotune/core/error.hpp"
#include "tune/backend.hpp"
#include "tune/epigraph_problem.hpp"
#include "tune/parameter_scaling.hpp"
#include "tune/random_starts.hpp"

namespace aerotune {

namespace tune_detail {

TuneTermination termination_for(StopReason reason) {
  switch (reason) {
    case StopReason::kNone: return TuneTermination::kConverged;
    case StopReason::kEvaluationError: return TuneTermination::kStopped;
    case StopReason::kMaxEvaluations: return TuneTermination::kMaxEvaluations;
    case StopReason::kMaxIterations: return TuneTermination::kMaxIterations;
    case StopReason::kMaxTime: return TuneTermination::kMaxTime;
    case StopReason::kStopped: return TuneTermination::kStopped;
    case StopReason::kNonFinite: return TuneTermination::kNumericalFailure;
    case StopReason::kSoftTolerance: return TuneTermination::kSoftTolerance;
    case StopReason::kFeasible: return TuneTermination::kConverged;
  }
  return TuneTermination::kNumericalFailure;
}

}  // namespace tune_detail

namespace {

using namespace tune_detail;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Physical values x in optimiser scaling, inside the scaled bounds (the
// inverse map may land a rounding outside them).
void to_scaled_in_bounds(const VariableScaling& scaling, const Eigen::VectorXd& x, double* y) {
  scaling.to_scaled(x, y);
  for (int i = 0; i < static_cast<int>(x.size()); ++i) {
    y[i] = std::clamp(y[i], scaling.scale(i).y_lower, scaling.scale(i).y_upper);
  }
}

// One solve of `problem` from z with the backend the options name.
BackendOutcome solve(EpigraphProblem& problem, const TuneOptions& options, std::vector<double>& z) {
  return options.backend == TuneBackend::kIpopt ? solve_with_ipopt(problem, options, z)
                                                : solve_with_nlopt(problem, options, z);
}

// Evaluates a subset of the goals through a full evaluator (the first,
// stabilising phase of a start).
class SubsetEvaluator final : public GoalEvaluator {
 public:
  SubsetEvaluator(GoalEvaluator& full, const std::vector<int>& goals) : full_(full), goals_(goals) {}
  void evaluate(const Eigen::VectorXd& tunable_values, bool gradient,
                std::vector<std::vector<GoalValue>>& out) override {
    full_.evaluate_subset(tunable_values, gradient, goals_, out);
  }

 private:
  GoalEvaluator& full_;
  const std::vector<int>& goals_;
};

struct StartRecord {
  StartSummary summary;
  bool has_best = false;
  PointScore score;
  Eigen::VectorXd best_x;
  std::exception_ptr exception;
};

// Everything the workers share. Mutable state is the stop flag, the
// factory (serialised) and the progress bookkeeping (serialised).
struct Run {
  const ProblemLayout& layout;
  const VariableScaling& scaling;
  const Eigen::VectorXd& y0;
  const TuneOptions& options;
  const GoalEvaluatorFactory& factory;
  Clock::time_point solve_start;
  // The stabilising goals (TuneOptions::stabilise_first) and their layout;
  // null when there are none or the option is off.
  const ProblemLayout* stabilising_layout = nullptr;
  std::vector<int> stabilising_goals;

  std::vector<StartRecord> records;
  std::atomic<int> next{0};
  std::atomic<bool> stop{false};
  std::mutex factory_mutex;

  std::mutex progress_mutex;
  int finished = 0;
  int best = -1;
  int evaluations = 0;
  std::exception_ptr callback_exception;

  Run(const ProblemLayout& l, const VariableScaling& s, const Eigen::VectorXd& y, const TuneOptions& o,
      const GoalEvaluatorFactory& f, int starts)
      : layout(l), scaling(s), y0(y), options(o), factory(f), records(starts) {}
};

std::vector<double> to_vector(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

void run_start(Run& run, int k) {
  StartRecord& record = run.records[k];
  StartSummary& summary = record.summary;
  summary.index = k;
  const Clock::time_point t0 = Clock::now();
  const int n = run.layout.num_tunables;
  const TuneOptions& options = run.options;

  Eigen::VectorXd y =
      start_point(run.scaling, run.y0, options.seed, k, options.unbounded_sample_half_width,
                  options.start_spread);
  Eigen::VectorXd x;
  run.scaling.to_physical(y.data(), x);
  summary.start_values = to_vector(x);

  std::unique_ptr<GoalEvaluator> evaluator;
  try {
    std::lock_guard<std::mutex> lock(run.factory_mutex);
    evaluator = run.factory();
    if (!evaluator) throw Error(ErrorKind::kInternal, "tune: the evaluator factory returned null");
  } catch (const std::exception& e) {
    record.exception = std::current_exception();
    summary.termination = TuneTermination::kStopped;
    summary.error = StartError::kEvaluationFailed;
    summary.message = e.what();
    summary.time_s = seconds_since(t0);
    return;
  }

  RunLimits limits;
  limits.max_evaluations = options.max_evaluations;
  // NLopt has no iteration count: a gradient evaluation stands for one.
  limits.max_gradient_evaluations = options.backend == TuneBackend::kNlopt
                                        ? options.max_iterations + 1
                                        : std::numeric_limits<int>::max();
  limits.max_time_s = options.max_time_in_seconds;
  limits.soft_tolerance = options.soft_tolerance;
  limits.soft_tolerance_window = options.soft_tolerance_window;
  limits.start_time = t0;
  limits.stop = &run.stop;

  EpigraphProblem problem(run.layout, run.scaling, *evaluator, limits);
  std::vector<double> z(n + 1);

  // Phase 1 (stabilise_first): at a start that fails a stabilising goal, or
  // where some goal is not finite (an unstable loop's responses overflow,
  // whichever goal sees them first), minimise the stabilising goals alone
  // until they are met and the whole problem is finite, and start the whole
  // problem from there. A start that cannot be stabilised ends, with the
  // reason.
  int phase1_evaluations = 0, phase1_gradient_evaluations = 0, phase1_iterations = 0;
  std::string phase1_note;
  if (run.stabilising_layout != nullptr) {
    SubsetEvaluator subset(*evaluator, run.stabilising_goals);
    std::vector<double> z1(n + 1);
    for (int i = 0; i < n; ++i) z1[i] = y[i];
    // At most two rounds: until the stabilising goals are met, then, where
    // the whole problem still overflows, as far as they can be pushed.
    for (int round = 0; round < 2; ++round) {
      RunLimits phase1_limits = limits;
      phase1_limits.soft_tolerance = 0.0;
      phase1_limits.stop_when_feasible = round == 0;
      if (round > 0) phase1_limits.max_evaluations = std::min(limits.max_evaluations, 100);
      EpigraphProblem phase1(*run.stabilising_layout, run.scaling, subset, phase1_limits);
      const bool evaluated = phase1.evaluate(z1.data(), false) == EpigraphProblem::Status::kOk;
      bool needed = evaluated && !phase1.best_score().feasible;
      if (evaluated && !needed) {
        for (int i = 0; i < n; ++i) z[i] = z1[i];
        needed = problem.evaluate(z.data(), false) == EpigraphProblem::Status::kNonFinite;
      }
      if (needed) {
        z1[n] = phase1.epigraph_start();
        phase1_iterations += solve(phase1, options, z1).iterations;
        if (phase1.has_best() && phase1.best_score().feasible) {
          to_scaled_in_bounds(run.scaling, phase1.best_values(), y.data());
          for (int i = 0; i < n; ++i) z1[i] = y[i];
          phase1_note = fmt::format("stabilised first in {} evaluations",
                                    phase1_evaluations + phase1.evaluations());
        } else {
          phase1_note = fmt::format("stabilising first failed after {} evaluations",
                                    phase1_evaluations + phase1.evaluations());
        }
      }
      phase1_evaluations += phase1.evaluations();
      phase1_gradient_evaluations += phase1.gradient_evaluations();
      if (!needed || !phase1.has_best() || !phase1.best_score().feasible) break;
    }
  }

  for (int i = 0; i < n; ++i) z[i] = y[i];
  BackendOutcome outcome;
  const auto status = problem.evaluate(z.data(), false);
  if (status == EpigraphProblem::Status::kStop) {
    outcome.termination = termination_for(problem.stop_reason());
    outcome.message = problem.stop_message();
    if (problem.stop_reason() == StopReason::kEvaluationError) {
      outcome.error = StartError::kEvaluationFailed;
    }
  } else if (status == EpigraphProblem::Status::kNonFinite) {
    outcome.termination = TuneTermination::kNumericalFailure;
    outcome.message = "at the start point, " + problem.non_finite_message() +
                      (phase1_note.empty() ? "" : "; the start could not be stabilised");
  } else {
    z[n] = problem.epigraph_start();
    outcome = solve(problem, options, z);
  }

  // The start's result (see prefer_final_point): a solver stopped by the
  // stall test or a limit can end on a trial point well behind its best
  // (an Ipopt start ended at soft 0.30 with 0.27 behind it).
  bool use_final = false;
  PointScore final_score;
  Eigen::VectorXd final_x;
  if (status == EpigraphProblem::Status::kOk && problem.final_point(z.data(), &final_score, &final_x)) {
    const PointScore* best = problem.has_best() ? &problem.best_score() : nullptr;
    use_final = prefer_final_point(final_score, best, run.layout.has_soft, options.soft_tolerance);
  }

  summary.termination = outcome.termination;
  summary.error = outcome.error;
  summary.message = outcome.message;
  if (!phase1_note.empty()) {
    summary.message = summary.message.empty() ? phase1_note : phase1_note + "; " + summary.message;
  }
  summary.iterations = outcome.iterations + phase1_iterations;
  summary.evaluations = problem.evaluations() + phase1_evaluations;
  summary.gradient_evaluations = problem.gradient_evaluations() + phase1_gradient_evaluations;
  record.exception = problem.exception();
  record.has_best = use_final || problem.has_best();
  if (record.has_best) {
    record.score = use_final ? final_score : problem.best_score();
    record.best_x = use_final ? final_x : problem.best_values();
    summary.best_values = to_vector(record.best_x);
    summary.feasible = record.score.feasible;
    summary.soft = record.score.soft;
    summary.hard = record.score.hard;
    if (!summary.feasible && (summary.termination == TuneTermination::kConverged ||
                              summary.termination == TuneTermination::kRoundoffLimited)) {
      summary.termination = TuneTermination::kInfeasible;
    }
  }
  summary.time_s = seconds_since(t0);
}

// Best start: feasible first, then smallest soft; ties to the lower index.
bool record_better(const StartRecord& a, const StartRecord& b, bool has_soft) {
  if (!a.has_best) return false;
  if (!b.has_best) return true;
  if (better(a.score, b.score, has_soft)) return true;
  if (better(b.score, a.score, has_soft)) return false;
  return a.summary.index < b.summary.index;
}

void report_progress(Run& run, int k) {
  std::lock_guard<std::mutex> lock(run.progress_mutex);
  const StartRecord& record = run.records[k];
  ++run.finished;
  run.evaluations += record.summary.evaluations;
  if (record.has_best &&
      (run.best < 0 || record_better(record, run.records[run.best], run.layout.has_soft))) {
    run.best = k;
  }
  if (run.options.evaluation_errors == EvaluationErrorPolicy::kFail &&
      record.summary.error == StartError::kEvaluationFailed) {
    run.stop = true;
  }
  if (!run.options.progress || run.callback_exception) return;
  TuneProgress progress;
  progress.start = k;
  progress.starts_finished = run.finished;
  progress.starts_total = static_cast<int>(run.records.size());
  progress.best_soft = std::numeric_limits<double>::quiet_NaN();
  progress.best_hard = std::numeric_limits<double>::quiet_NaN();
  if (run.best >= 0) {
    const StartRecord& best = run.records[run.best];
    progress.best_feasible = best.score.feasible;
    progress.best_soft = best.score.soft;
    progress.best_hard = best.score.hard;
  }
  progress.evaluations = run.evaluations;
  progress.elapsed_s = seconds_since(run.solve_start);
  try {
    if (!run.options.progress(progress)) run.stop = true;
  } catch (...) {
    run.callback_exception = std::current_exception();
    run.stop = true;
  }
}

void worker(Run& run) {
  const int starts = static_cast<int>(run.records.size());
  for (int k = run.next.fetch_add(1); k < starts; k = run.next.fetch_add(1)) {
    if (run.stop) {
      run.records[k].summary.index = k;
      run.records[k].summary.termination = TuneTermination::kNotRun;
      continue;
    }
    run_start(run, k);
    report_progress(run, k);
  }
}

std::string describe_value(const GoalReport& g) {
  std::string text = fmt::format("goal '{}' ({}) on model '{}': {:.4g}", g.name, g.kind,
                                 g.model_name, g.value);
  if (!g.where.empty()) text += fmt::format(" at {}", g.where);
  return text;
}

}  // namespace

TuneResult tune(const Architecture& architecture, const std::vector<const Goal*>& goals,
                const GoalEvaluatorFactory& evaluators, const TuneOptions& options) {
  const Clock::time_point t_setup = Clock::now();
  std::string message;
  if (!validate(options, &message)) throw InputError(message);
  if (!evaluators) throw InputError("tune: no evaluator factory");

  const std::vector<int> tunables = architecture.tunable_parameters();
  const int n = static_cast<int>(tunables.size());
  if (n == 0) throw InputError("tune: the architecture has no tunable parameters");
  for (const Goal* goal : goals) {
    if (goal == nullptr) continue;  // ProblemLayout reports it
    for (int model : goal->models()) {
      if (model < 0 || model >= architecture.num_models()) {
        throw InputError(fmt::format("tune: goal '{}' names model {}, but the architecture has "
                                     "models 0..{}",
                                     goal->name(), model, architecture.num_models() - 1));
      }
    }
  }
  const ProblemLayout layout(goals, n, options.feasibility_tolerance,
                             options.backend == TuneBackend::kIpopt
                                 ? options.ipopt_epigraph_lower_bound
                                 : -std::numeric_limits<double>::infinity());

  const Eigen::VectorXd all_values = architecture.parameter_values();
  Eigen::VectorXd x0(n), lower(n), upper(n);
  for (int i = 0; i < n; ++i) {
    const Parameter& p = architecture.parameter(tunables[i]);
    x0[i] = all_values[tunables[i]];
    lower[i] = p.lower;
    upper[i] = p.upper;
    if (!(lower[i] < upper[i]) || !(lower[i] <= x0[i] && x0[i] <= upper[i])) {
      throw InputError(fmt::format("tune: parameter {} starts at {} outside its bounds [{}, {}]",
                                   architecture.parameter_ref(tunables[i]).name, x0[i], lower[i],
                                   upper[i]));
    }
  }
  const VariableScaling scaling(x0, lower, upper, options.scaling, options.log_floor_fraction);
  Eigen::VectorXd y0(n);
  to_scaled_in_bounds(scaling, x0, y0.data());

  int threads = options.threads;
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = std::min(threads, options.starts);

  TuneResult result;
  TuneSummary& summary = result.summary;
  summary.backend = options.backend;
  summary.nlopt_algorithm = options.nlopt_algorithm;
  summary.num_parameters = n;
  summary.num_constraints = layout.num_rows;
  summary.threads = threads;
  summary.seed = options.seed;
  // The final analysis's evaluator, made now so that a context that cannot
  // be built fails before any solve.
  std::unique_ptr<GoalEvaluator> analysis_evaluator = evaluators();
  if (!analysis_evaluator) throw Error(ErrorKind::kInternal, "tune: the evaluator factory returned null");
  summary.setup_time_s = seconds_since(t_setup);

  // Solve: every start, on `threads` workers.
  const Clock::time_point t_solve = Clock::now();
  Run run(layout, scaling, y0, options, evaluators, options.starts);
  run.solve_start = t_solve;
  std::vector<const Goal*> stabilising;
  for (std::size_t g = 0; g < goals.size(); ++g) {
    if (goals[g]->hard() && goals[g]->stabilising()) {
      stabilising.push_back(goals[g]);
      run.stabilising_goals.push_back(static_cast<int>(g));
    }
  }
  std::unique_ptr<ProblemLayout> stabilising_layout;
  if (options.stabilise_first && !stabilising.empty() && stabilising.size() < goals.size()) {
    stabilising_layout = std::make_unique<ProblemLayout>(
        stabilising, n, options.feasibility_tolerance, -std::numeric_limits<double>::infinity());
    run.stabilising_layout = stabilising_layout.get();
  }
  if (threads == 1) {
    worker(run);
  } else {
    std::vector<std::thread> pool;
    pool.reserve(threads);
    for (int i = 0; i < threads; ++i) pool.emplace_back(worker, std::ref(run));
    for (std::thread& t : pool) t.join();
  }
  summary.solve_time_s = seconds_since(t_solve);
  if (run.callback_exception) std::rethrow_exception(run.callback_exception);

  int best = -1;
  std::exception_ptr first_exception;
  for (StartRecord& record : run.records) {
    if (!first_exception && record.exception) first_exception = record.exception;
    if (record.has_best && (best < 0 || record_better(record, run.records[best], layout.has_soft))) {
      best = record.summary.index;
    }
  }
  if (options.evaluation_errors == EvaluationErrorPolicy::kFail && first_exception) {
    std::rethrow_exception(first_exception);
  }
  if (best < 0) {
    if (first_exception) std::rethrow_exception(first_exception);
    const StartSummary& s0 = run.records[0].summary;
    throw NumericalError(fmt::format("tune: no start reached an evaluated point (start 0: {}: {})",
                                     to_string(s0.termination), s0.message));
  }
  for (StartRecord& record : run.records) {
    summary.iterations += record.summary.iterations;
    summary.evaluations += record.summary.evaluations;
    summary.gradient_evaluations += record.summary.gradient_evaluations;
    summary.starts.push_back(std::move(record.summary));
  }

  // Final analysis: every goal at the best point, on a fresh evaluator.
  const Clock::time_point t_analysis = Clock::now();
  const Eigen::VectorXd& best_x = run.records[best].best_x;
  GoalEvaluation final_values = evaluate_goal_reports(architecture, goals, *analysis_evaluator,
                                                      best_x, options.feasibility_tolerance);
  ++summary.evaluations;
  summary.goals = std::move(final_values.goals);
  summary.worst_hard = final_values.worst_hard;
  const double soft = final_values.soft, hard = final_values.hard;
  summary.best_start = best;
  summary.soft = layout.has_soft ? soft : std::numeric_limits<double>::quiet_NaN();
  summary.hard = layout.has_hard ? hard : std::numeric_limits<double>::quiet_NaN();
  summary.feasible = !layout.has_hard || hard <= 1.0 + options.feasibility_tolerance;
  summary.termination = summary.starts[best].termination;
  summary.message = summary.starts[best].message;
  if (!summary.feasible) {
    summary.termination = TuneTermination::kInfeasible;
    const GoalReport& worst = summary.goals[summary.worst_hard];
    summary.message = fmt::format(
        "no start met every hard goal; furthest from met: {}, {:.3g} above its bound of 1 "
        "({:.1f}% over)",
        describe_value(worst), worst.value - 1.0, 100.0 * (worst.value - 1.0));
  }

  for (int i = 0; i < n; ++i) {
    const tune_detail::ParameterScale& sc = scaling.scale(i);
    const double y = scaling.to_scaled(i, best_x[i]);
    const bool at_lower = std::isfinite(sc.y_lower) && y - sc.y_lower <= options.active_bound_tolerance;
    const bool at_upper = std::isfinite(sc.y_upper) && sc.y_upper - y <= options.active_bound_tolerance;
    if (!at_lower && !at_upper) continue;
    ActiveBound bound;
    bound.parameter = tunables[i];
    bound.name = architecture.parameter_ref(tunables[i]).name;
    bound.value = best_x[i];
    bound.upper = at_upper;
    bound.bound = at_upper ? sc.upper : sc.lower;
    summary.active_bounds.push_back(std::move(bound));
  }

  result.tunable_values = best_x;
  result.parameters = all_values;
  for (int i = 0; i < n; ++i) result.parameters[tunables[i]] = best_x[i];
  summary.analysis_time_s = seconds_since(t_analysis);
  summary.total_time_s = seconds_since(t_setup);
  return result;
}

}  // namespace aerotune
