// The frequency-domain fit on the R-50 hover structure (36 free
// parameters, 12 pairs, 100 frequencies each over its band, exact
// responses at coherence 0.9) from start values 10-25 % away from the
// published ones; and one cost-and-Jacobian evaluation, the fit's unit of
// work. Counters: the iterations, the cost at start and end and the worst
// relative error of a fitted parameter against the published value.
#include <benchmark/benchmark.h>

#include <cmath>

#include "aerotune/ident/cifer_cost.hpp"
#include "aerotune/ident/frequency_fit.hpp"
#include "ident/fit_test_data.hpp"
#include "ident/r50_term_model.hpp"

namespace {

using namespace aerotune;

struct R50Case {
  FitModel truth, start;
  std::vector<MeasuredResponse> data;
};

const R50Case& r50_case() {
  static const R50Case c = [] {
    R50Case out;
    out.truth = testing::fit_model(testing::r50_term_model());
    for (const auto& pair : testing::r50_pairs()) {
      const auto [from, to] = testing::r50_fit_band_hz(pair.second);
      out.data.push_back(testing::exact_responses(out.truth, out.truth.values(), {pair},
                                                  testing::log_grid_hz(from, to, 100), 0.9)[0]);
    }
    out.start = out.truth;
    int i = 0;
    for (auto& p : out.start.parameters) {
      if (!p.free) continue;
      p.value *= 1.0 + (i % 2 == 0 ? 1.0 : -1.0) * (0.10 + 0.15 * (i % 5) / 4.0);
      ++i;
    }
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
  for (int k = 0; k < c.truth.num_parameters(); ++k) {
    const double v = c.truth.parameters[k].value;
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
