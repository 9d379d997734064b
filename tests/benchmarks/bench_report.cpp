// `aerotune report` of the reference design, stage by stage: the analysis
// and goal evaluation it shares with `analyze`, the figures' data
// (design_figures), and the page (report_page_html with the JSON dump).
// The figure of merit is the whole, against the one second.
#include <benchmark/benchmark.h>

#include "aerotune/report/design_figures.hpp"
#include "aerotune/report/report_page.hpp"
#include "support/reference_problem.hpp"

namespace aerotune {
namespace {

struct Design {
  Architecture arch;
  AnalysisOptions options;
};

Design reference_design() {
  const TuningSpec& spec = testing::reference_spec();
  Design d{build_architecture(spec), {}};
  const std::string gains = testing::source_path("tests/fixtures/tune/r50.gains.yaml");
  apply_gains(load_gains_file(gains), gains, d.arch);
  d.options.grid_rad_s = frequency_grid_rad_s(spec);
  return d;
}

void BM_ReportAnalysis(benchmark::State& state) {
  const Design d = reference_design();
  for (auto _ : state) {
    ArchitectureAnalysis a = analyze_architecture(d.arch, d.options);
    GoalEvaluation g = evaluate_spec_goals(testing::reference_spec(), d.arch,
                                           make_spec_goals(testing::reference_spec(), d.arch));
    benchmark::DoNotOptimize(a);
    benchmark::DoNotOptimize(g);
  }
}
BENCHMARK(BM_ReportAnalysis)->Unit(benchmark::kMillisecond);

// The design with its analysis and goal values, as the report starts from.
struct Analysed {
  Design d = reference_design();
  ArchitectureAnalysis a = analyze_architecture(d.arch, d.options);
  GoalEvaluation g = evaluate_spec_goals(testing::reference_spec(), d.arch,
                                         make_spec_goals(testing::reference_spec(), d.arch));
};

void BM_ReportFigures(benchmark::State& state) {
  const Analysed x;
  for (auto _ : state) benchmark::DoNotOptimize(design_figures(testing::reference_spec(), x.d.arch, x.g, x.a));
}
BENCHMARK(BM_ReportFigures)->Unit(benchmark::kMillisecond);

void BM_ReportPage(benchmark::State& state) {
  const Analysed x;
  const nlohmann::ordered_json data = {{"figures", design_figures(testing::reference_spec(), x.d.arch, x.g, x.a)}};
  std::size_t bytes = 0;
  for (auto _ : state) bytes = report_page_html(data, "r50").size();
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_ReportPage)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace aerotune

BENCHMARK_MAIN();
