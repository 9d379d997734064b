// Monte Carlo analysis of the reference design (tests/fixtures/tune/r50.gains.yaml
// on specs/r50-inner-loop.yaml): samples of the nominal model's three
// uncertain parameters (Lb, Ma, tau_f), every goal, the margins at every
// analysis point and the step metrics of every axis on each.
//
//   bench_montecarlo --benchmark_filter=Samples/10000   # the "< 10 s on two cores" target
// The per-sample stages, one sample on one thread, show where the time goes.
#include <benchmark/benchmark.h>

#include "aerotune/architecture/analysis.hpp"
#include "aerotune/io/gains_file.hpp"
#include "aerotune/problem/tuning_spec.hpp"
#include "aerotune/uncertainty/monte_carlo.hpp"
#include "support/reference_problem.hpp"

namespace aerotune {
namespace {

struct Design {
  TuningSpec spec;
  Eigen::VectorXd parameters;
  Design() : spec(testing::reference_spec()) {
    Architecture arch = build_architecture(spec);
    const std::string gains = testing::source_path("tests/fixtures/tune/r50.gains.yaml");
    apply_gains(load_gains_file(gains), gains, arch);
    parameters = arch.parameter_values();
  }
};

const Design& design() {
  static const Design d;
  return d;
}

// range(0) samples on range(1) threads (0: every core).
void BM_MonteCarloSamples(benchmark::State& state) {
  const Design& d = design();
  MonteCarloOptions o;
  o.samples = static_cast<int>(state.range(0));
  o.threads = static_cast<int>(state.range(1));
  MonteCarloResult r;
  for (auto _ : state) {
    r = run_monte_carlo(d.spec, d.parameters, o);
    benchmark::DoNotOptimize(r.samples.data());
  }
  state.counters["threads"] = r.threads;
  state.counters["unstable"] = r.unstable;
  state.counters["disk_share_met"] = r.goals[0].share_met;
  state.counters["per_sample_ms"] = 1e3 * r.time_s / static_cast<double>(r.samples.size());
}
BENCHMARK(BM_MonteCarloSamples)
    ->Args({200, 1})
    ->Args({10000, 0})
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

// The stages of one sample: the architecture around the sampled model,
// the goals built and evaluated, and the analysis (margins, steps).
void BM_SampleStage(benchmark::State& state) {
  const Design& d = design();
  const int stage = static_cast<int>(state.range(0));
  Architecture arch = build_architecture(d.spec);
  arch.set_parameter_values(d.parameters);
  const auto goals = make_spec_goals(d.spec, arch);
  for (auto _ : state) {
    if (stage == 0) {
      Architecture a = build_architecture(d.spec);
      benchmark::DoNotOptimize(&a);
    } else if (stage == 1) {
      benchmark::DoNotOptimize(make_spec_goals(d.spec, arch).size());
    } else if (stage == 2) {
      benchmark::DoNotOptimize(evaluate_spec_goals(d.spec, arch, goals).soft);
    } else {
      benchmark::DoNotOptimize(analyze_architecture(arch, analysis_options(d.spec)).loops.size());
    }
  }
  state.SetLabel(stage == 0 ? "build architecture (3 models)"
                 : stage == 1 ? "make goals"
                 : stage == 2 ? "evaluate goals (3 models)"
                              : "analysis (3 models)");
}
BENCHMARK(BM_SampleStage)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace aerotune

BENCHMARK_MAIN();
