// The reference tune (docs/reference/tuning-problem.md, "The reference
// spec, exactly"): specs/r50-inner-loop.yaml as `aerotune tune` reads it
// (start values, bounds, the reference goals), tuned
// with one start on one thread and with N starts on every thread.
// Counters: the result (soft, hard, feasible) and the work (evaluations,
// iterations) per tune.
//
//   bench_tune --benchmark_filter=OneStart   # the "< 0.1 s per start" target
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <iostream>
#include <memory>
#include <thread>
#include <vector>

#include "aerotune/problem/tuning_spec.hpp"
#include "aerotune/tune/tune.hpp"
#include "aerotune/uncertainty/worst_case.hpp"
#include "support/reference_problem.hpp"

namespace aerotune {
namespace {

struct ReferenceProblem {
  TuningSpec spec;
  Architecture architecture;
  std::vector<std::unique_ptr<Goal>> goals;  // the spec's: what `aerotune tune` solves

  ReferenceProblem()
      : spec(testing::reference_spec()),
        architecture(build_architecture(spec)),
        goals(make_spec_goals(spec, architecture)) {}
};

const ReferenceProblem& reference() {
  static const ReferenceProblem problem;
  return problem;
}

void run(benchmark::State& state, const TuneOptions& options) {
  const ReferenceProblem& p = reference();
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

}  // namespace
}  // namespace aerotune

BENCHMARK_MAIN();
