// The commands on a large model, each the whole `aerotune` process as a
// user runs it: a 2000-state plant (the R-50 hover model with 993 lightly
// damped structural modes on p and q, tests/support/structural_modes.hpp),
// written once by this benchmark to build/tests/structural-2000.yaml with a
// spec around it, structural-2000.spec.yaml (the reference spec's
// architecture, goals and grid on that one model).
//
//   bench_large_model --benchmark_filter=ModelInfo   # aerotune model info
//   bench_large_model --benchmark_filter=Freqresp    # 1000 frequencies, dlat -> p
//   bench_large_model --benchmark_filter=Analyze     # aerotune analyze of the spec
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <fstream>
#include <limits.h>
#include <string>
#include <vector>

#include "aerotune/io/model_file.hpp"
#include "support/reference_problem.hpp"
#include "support/run_quietly.hpp"
#include "support/structural_modes.hpp"

namespace aerotune {
namespace {

constexpr int kStates = 2000;

// The folder of this executable (build/tests), where the files are written.
std::string own_folder() {
  char path[PATH_MAX] = {};
  const ssize_t n = ::readlink("/proc/self/exe", path, sizeof(path) - 1);
  std::string p(path, n > 0 ? static_cast<std::size_t>(n) : 0);
  return p.substr(0, p.find_last_of('/'));
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

struct LargeFiles {
  std::string model, spec;
  LargeFiles() {
    const std::string folder = own_folder();
    model = folder + "/structural-2000.yaml";
    spec = folder + "/structural-2000.spec.yaml";
    const Model hover = load_model_file(testing::source_path("models/r50-hover.yaml"));
    const StateSpace sys = testing::with_structural_modes(
        hover.system, testing::structural_modes_for_states(kStates, hover.system.num_states()));
    std::ofstream(model, std::ios::binary) << testing::model_file_text(
        sys, "structural-2000",
        "R-50 hover with 993 structural modes on p and q (tests/support/structural_modes.hpp)");
    std::ofstream(spec, std::ios::binary) << testing::spec_text_around(
        read_text(testing::source_path("specs/r50-inner-loop.yaml")), "structural-2000",
        "structural-2000.yaml");
  }
};

const LargeFiles& files() {
  static const LargeFiles f;
  return f;
}

void time_command(benchmark::State& state, const std::vector<std::string>& args) {
  std::vector<std::string> argv = {AEROTUNE_EXE};
  argv.insert(argv.end(), args.begin(), args.end());
  for (auto _ : state) {
    if (!testing::run_quietly(argv)) {
      state.SkipWithError("the command failed");
      break;
    }
  }
}

void BM_LargeModelInfo(benchmark::State& state) { time_command(state, {"model", "info", files().model}); }
BENCHMARK(BM_LargeModelInfo)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

void BM_LargeModelFreqresp(benchmark::State& state) {
  time_command(state, {"model", "freqresp", files().model, "--from", "dlat", "--to", "p", "--hz",
                       "0.01:100:1000"});
}
BENCHMARK(BM_LargeModelFreqresp)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

void BM_LargeAnalyze(benchmark::State& state) { time_command(state, {"analyze", files().spec}); }
BENCHMARK(BM_LargeAnalyze)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace
}  // namespace aerotune

BENCHMARK_MAIN();
