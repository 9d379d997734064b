// `aerotune report` of the reference design, stage by stage: the analysis
// and goal evaluation it shares with `analyze`, the figures' data
// (design_figures), and the page (report_page_html with the JSON dump).
// The figure of merit is the whole command, BM_ReportCommand: the aerotune
// executable run as a user runs it (start-up, spec and models read, the
// page written atomically), against the one second.
#include <benchmark/benchmark.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "aerotune/report/design_figures.hpp"
#include "aerotune/report/report_page.hpp"
#include "support/reference_problem.hpp"
#include "support/run_quietly.hpp"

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

// `aerotune report` of the reference design, the whole process, in the
// source directory as the README runs it. Counter: `bytes` of the page.
void BM_ReportCommand(benchmark::State& state) {
  const std::string out = std::string(P_tmpdir) + "/aerotune-bench-report-" + std::to_string(::getpid()) + ".html";
  std::vector<std::string> argv = {AEROTUNE_EXE, "report", "specs/r50-inner-loop.yaml", "--gains",
                                   "tests/fixtures/tune/r50.gains.yaml", "-o", out};
  if (::chdir(AEROTUNE_SOURCE_DIR) != 0) state.SkipWithError("cannot enter the source directory");
  for (auto _ : state) {
    if (!testing::run_quietly(argv)) {
      state.SkipWithError("aerotune report failed");
      break;
    }
  }
  struct stat st {};
  if (::stat(out.c_str(), &st) == 0) state.counters["bytes"] = static_cast<double>(st.st_size);
  std::remove(out.c_str());
}
BENCHMARK(BM_ReportCommand)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace aerotune

BENCHMARK_MAIN();
