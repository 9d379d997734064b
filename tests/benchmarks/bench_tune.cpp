// The reference tune (docs/reference/tuning-problem.md, "The reference
// spec, exactly"): specs/r50-inner-loop.yaml as `aerotune tune` reads it
// (start values, bounds, the reference goals), tuned
// with one start on one thread and with N starts on every thread.
// Counters: the result (soft, hard, feasible) and the work (evaluations,
// iterations) per tune. The same spec on plants grown by lightly damped
// structural modes on p and q (tests/support/structural_modes.hpp) gives
// the cost's growth with the plant's order.
//
//   bench_tune --benchmark_filter=OneStart   # the "< 0.1 s per start" target
//   bench_tune --benchmark_filter=Structural # 14, 54, 114, 314 states
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <iostream>
#include <map>
#include <memory>
#include <thread>
#include <utility>
#include <vector>

#include "aerotune/problem/tuning_spec.hpp"
#include "aerotune/tune/tune.hpp"
#include "aerotune/uncertainty/worst_case.hpp"
#include "support/reference_problem.hpp"
#include "support/structural_modes.hpp"

namespace aerotune {
namespace {

struct ReferenceProblem {
  TuningSpec spec;
  Architecture architecture;
  std::vector<std::unique_ptr<Goal>> goals;  // the spec's: what `aerotune tune` solves

  explicit ReferenceProblem(TuningSpec s)
      : spec(std::move(s)),
        architecture(build_architecture(spec)),
        goals(make_spec_goals(spec, architecture)) {}
};

const ReferenceProblem& reference() {
  static const ReferenceProblem problem(testing::reference_spec());
  return problem;
}

// The reference spec on plants of `states` states (14: the R-50 models).
const ReferenceProblem& structural(int states) {
  static std::map<int, std::unique_ptr<ReferenceProblem>> problems;
  auto& p = problems[states];
  if (!p) p = std::make_unique<ReferenceProblem>(testing::spec_with_states(testing::reference_spec(), states));
  return *p;
}

void run(benchmark::State& state, const TuneOptions& options, const ReferenceProblem& p = reference()) {
  TuneSummary last;
  for (auto _ : state) {
    TuneResult r = tune(p.architecture, p.goals, options, p.spec.goal_context);
    last = r.summary;
    benchmark::DoNotOptimize(r.tunable_values.data());
  }
  state.counters["soft"] = last.soft;
  state.counters["hard"] = last.hard;
  state.counters["feasible"] = last.feasible ? 1 : 0;
  state.counters["evaluations"] = last.evaluations;
  state.counters["gradient_evals"] = last.gradient_evaluations;
  state.counters["iterations"] = last.iterations;
  state.counters["threads"] = last.threads;
  // Seconds per goal-set evaluation (the tune's time over its evaluations).
  state.counters["per_evaluation"] = benchmark::Counter(
      static_cast<double>(last.evaluations) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(std::string(to_string(last.termination)));
  // AEROTUNE_BENCH_REPORT=1: the full report of the last tune on stderr.
  if (std::getenv("AEROTUNE_BENCH_REPORT") != nullptr) std::cerr << last.full_report();
}

// range(0): 0 NLopt SLSQP, 1 Ipopt.
TuneBackend backend_of(int64_t code) { return code == 1 ? TuneBackend::kIpopt : TuneBackend::kNlopt; }

void BM_ReferenceTuneOneStart(benchmark::State& state) {
  TuneOptions options = reference().spec.tuning;
  options.backend = backend_of(state.range(0));
  options.starts = 1;
  options.threads = 1;
  run(state, options);
}
BENCHMARK(BM_ReferenceTuneOneStart)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// range(0): backend; range(1): starts N, on every hardware thread.
void BM_ReferenceTuneAllThreads(benchmark::State& state) {
  TuneOptions options = reference().spec.tuning;
  options.backend = backend_of(state.range(0));
  options.starts = static_cast<int>(state.range(1));
  options.threads = 0;
  options.seed = 1;
  run(state, options);
}
BENCHMARK(BM_ReferenceTuneAllThreads)
    ->Args({0, 8})
    ->Args({1, 8})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

// Worst-case tuning of the reference spec over Lb, Ma, tau_f +-20 %
// (specs/r50-inner-loop-worst-case.yaml): rounds of tune (the spec's 8
// starts, every thread) and box search until no hard goal is violated.
// The "< 10 s" target of issue 19.
void BM_WorstCaseReferenceTune(benchmark::State& state) {
  const TuningSpec spec = load_tuning_spec(testing::source_path("specs/r50-inner-loop-worst-case.yaml"));
  TuneOptions options = spec.tuning;
  options.threads = 0;
  WorstCaseResult last;
  for (auto _ : state) {
    last = tune_worst_case(spec, options, WorstCaseOptions{});
    benchmark::DoNotOptimize(last.result.tunable_values.data());
  }
  state.counters["rounds"] = static_cast<double>(last.rounds.size());
  state.counters["models_added"] = static_cast<double>(last.added.size());
  state.counters["converged"] = last.converged ? 1 : 0;
  state.counters["soft"] = last.result.summary.soft;
  state.counters["worst_hard"] = last.rounds.back().worst.hard;
  int search = 0;
  for (const WorstCaseRound& r : last.rounds) search += r.worst.evaluations;
  state.counters["search_evals"] = search;
}
BENCHMARK(BM_WorstCaseReferenceTune)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

// range(0): the plant's order (14, 54, 114, 314), every model; one SLSQP
// start (the spec's) on one thread.
void BM_StructuralTuneOneStart(benchmark::State& state) {
  const ReferenceProblem& p = structural(static_cast<int>(state.range(0)));
  TuneOptions options = p.spec.tuning;
  options.starts = 1;
  options.threads = 1;
  run(state, options, p);
}
BENCHMARK(BM_StructuralTuneOneStart)
    ->Arg(14)
    ->Arg(54)
    ->Arg(114)
    ->Arg(314)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// One evaluation of every spec goal on every model with gradients, at the
// spec's start, after a warm-up evaluation.
void evaluate(benchmark::State& state, const ReferenceProblem& p, bool structured_poles) {
  Architecture arch = p.architecture;
  GoalContextOptions options = p.spec.goal_context;
  options.structured_poles = structured_poles;
  GoalContext context(arch, options);
  std::vector<GoalValue> out;
  context.prepare();
  for (const auto& g : p.goals) g->evaluate(context, true, out);
  for (auto _ : state) {
    context.prepare();
    for (const auto& g : p.goals) g->evaluate(context, true, out);
    benchmark::DoNotOptimize(out.data());
  }
}

// range(0): the plant's order.
void BM_StructuralEvaluation(benchmark::State& state) {
  evaluate(state, structural(static_cast<int>(state.range(0))), true);
}
BENCHMARK(BM_StructuralEvaluation)
    ->Arg(14)
    ->Arg(54)
    ->Arg(114)
    ->Arg(314)
    ->Unit(benchmark::kMillisecond);

// The same with the closed-loop poles always from the dense QR iteration,
// about the size from which the loop's small determinant is used
// (LoopPoles::kWorthwhileStates).
void BM_StructuralEvaluationDensePoles(benchmark::State& state) {
  evaluate(state, structural(static_cast<int>(state.range(0))), false);
}
BENCHMARK(BM_StructuralEvaluationDensePoles)
    ->Arg(164)
    ->Arg(214)
    ->Arg(314)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StructuralEvaluation)->Arg(164)->Arg(214)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace aerotune

BENCHMARK_MAIN();
