// The frequency-domain fit on the shipped R-50 hover structure
// (models/r50-hover.structure.yaml: 39 free parameters, 12 pairs, 100
// frequencies each over its band, exact responses at coherence 0.9 from
// the published derivatives and 10 ms delays) from the structure's start
// values, 10-25 % away from the published ones; and one cost-and-Jacobian
// evaluation, the fit's unit of work. Counters: the iterations, the cost at
// start and end and the worst relative error of a fitted parameter against
// the truth.
#include <benchmark/benchmark.h>

#include <cmath>

#include "aerotune/ident/cifer_cost.hpp"
#include "aerotune/ident/frequency_fit.hpp"
#include "ident/r50_structure.hpp"

namespace {

using namespace aerotune;

struct R50Case {
  FitModel start;
  Eigen::VectorXd truth;
  std::vector<MeasuredResponse> data;
};

const R50Case& r50_case() {
  static const R50Case c = [] {
    R50Case out;
    out.start = testing::r50_fit_model();
    out.truth = testing::r50_published_values(0.01);
    out.data = testing::r50_exact_data(out.truth, 100, 0.9);
    return out;
  }();
  return c;
}

void BM_FitR50FromStart(benchmark::State& state) {
  const R50Case& c = r50_case();
  FrequencyFitResult fit;
  for (auto _ : state) {
    fit = fit_frequency_responses(c.start, c.data);
    benchmark::DoNotOptimize(fit.values.data());
  }
  double worst = 0.0;
  for (int k = 0; k < c.truth.size(); ++k) {
    const double v = c.truth[k];
    if (v != 0.0) worst = std::max(worst, std::abs(fit.values[k] - v) / std::abs(v));
  }
  state.counters["free"] = static_cast<double>(fit.free_parameters.size());
  state.counters["iterations"] = fit.summary.iterations;
  state.counters["initial_cost"] = fit.summary.initial_cost;
  state.counters["final_cost"] = fit.average_cost;
  state.counters["worst_rel_error"] = worst;
  state.SetLabel(to_string(fit.summary.termination));
}
BENCHMARK(BM_FitR50FromStart)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_CostAndJacobianR50(benchmark::State& state) {
  const R50Case& c = r50_case();
  CiferCost cost(c.start, c.data);
  const Eigen::VectorXd v = c.start.values();
  Eigen::VectorXd r;
  Eigen::MatrixXd jac;
  for (auto _ : state) {
    cost.evaluate(v, r, &jac);
    benchmark::DoNotOptimize(jac.data());
  }
  state.counters["residuals"] = cost.num_residuals();
}
BENCHMARK(BM_CostAndJacobianR50)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
