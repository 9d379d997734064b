// The full four-axis outward sweep of the reference spec (what `aerotune
// sweep specs/r50-inner-loop.yaml` runs: one axis at a time, 0.1 Hz steps,
// bisection to 0.02 Hz, one warm-started re-tune per step), and the
// hand-computable one-axis case of the tests for scale. Counters: steps
// tried, goal-set evaluations, and the highest wn reached per axis.
//
//   bench_sweep --benchmark_filter=Reference   # minutes: one iteration
#include <benchmark/benchmark.h>

#include <string>

#include "aerotune/sweep/sweep.hpp"

namespace aerotune {
namespace {

void run(benchmark::State& state, const std::string& spec_path) {
  const TuningSpec spec = load_tuning_spec(std::string(AEROTUNE_SOURCE_DIR) + "/" + spec_path);
  SweepOptions options;
  options.tune = spec.tuning;
  options.tune.starts = 1;
  options.tune.threads = static_cast<int>(state.range(0));
  SweepResult last;
  for (auto _ : state) {
    last = run_sweep(spec, options);
    benchmark::DoNotOptimize(last.steps.data());
  }
  int evaluations = 0;
  for (const SweepStep& s : last.steps) evaluations += s.evaluations;
  state.counters["steps"] = static_cast<double>(last.steps.size());
  state.counters["evaluations"] = evaluations;
  state.counters["feasible"] = last.feasible ? 1 : 0;
  for (const SweepAxisResult& a : last.axes) state.counters["wn_" + a.axis] = a.wn_hz;
}

void BM_ReferenceSweep(benchmark::State& state) { run(state, "specs/r50-inner-loop.yaml"); }
BENCHMARK(BM_ReferenceSweep)->Arg(1)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

void BM_RollOnlySweep(benchmark::State& state) { run(state, "tests/fixtures/sweep/roll-only.yaml"); }
BENCHMARK(BM_RollOnlySweep)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace aerotune

BENCHMARK_MAIN();
