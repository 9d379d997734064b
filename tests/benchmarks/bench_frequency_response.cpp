// 1000-frequency responses of the R-50-sized plant (14 states, 4 inputs, 7
// outputs): the evaluator's modal path (its default for this plant) and its
// Hessenberg path against a dense LU per frequency,
// continuous and discrete (ZOH at Ts = 0.01 s). Grid: log-spaced from 0.01 Hz
// to just under Nyquist (0.999 * 50 Hz), as the tuner uses.
#include <benchmark/benchmark.h>

#include <exception>
#include <fstream>
#include <random>
#include <string>

#include "aerotune/core/constants.hpp"
#include "aerotune/lti/discretize.hpp"
#include "aerotune/lti/frequency_response.hpp"
#include "aerotune/io/model_file.hpp"

namespace aerotune {
namespace {

constexpr double kTs = 0.01;
constexpr int kFrequencies = 1000;

struct Plant {
  StateSpace continuous;
  StateSpace discrete;
  std::string label;
};

// A stable random stand-in of the same size (fixed seed), used when the
// model file is missing or unreadable.
StateSpace random_stable_plant() {
  const int n = 14, m = 4, p = 7;
  std::mt19937 rng(14);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto random = [&](int rows, int cols) {
    Eigen::MatrixXd x(rows, cols);
    for (int j = 0; j < cols; ++j)
      for (int i = 0; i < rows; ++i) x(i, j) = normal(rng);
    return x;
  };
  // Shift a random matrix left of its spectral abscissa.
  Eigen::MatrixXd a = random(n, n) * 3.0;
  const double abscissa = a.eigenvalues().real().maxCoeff();
  a -= (abscissa + 0.5) * Eigen::MatrixXd::Identity(n, n);
  return StateSpace(a, random(n, m), random(p, n), Eigen::MatrixXd::Zero(p, m));
}

const Plant& plant() {
  static const Plant instance = [] {
    const std::string path = AEROTUNE_SOURCE_DIR "/models/r50-hover.yaml";
    StateSpace sys;
    std::string label;
    if (std::ifstream(path).good()) {
      try {
        sys = load_model_file(path).system;
        label = "models/r50-hover.yaml";
      } catch (const std::exception& e) {
        label = std::string("fallback: random stable system (r50-hover.yaml unreadable: ") +
                e.what() + ")";
      }
    } else {
      label = "fallback: random stable system (models/r50-hover.yaml not found)";
    }
    if (label.rfind("fallback", 0) == 0) sys = random_stable_plant();
    const StateSpace discrete = sys.is_discrete() ? sys : discretize(sys, kTs);
    label += " " + std::to_string(sys.num_states()) + " states " +
             std::to_string(sys.num_inputs()) + " in " + std::to_string(sys.num_outputs()) + " out";
    return Plant{sys, discrete, label};
  }();
  return instance;
}

const std::vector<double>& grid_rad_s() {
  static const std::vector<double> grid = [] {
    std::vector<double> w = logspace(0.01, 0.999 * 0.5 / kTs, kFrequencies);
    for (double& f : w) f *= 2.0 * kPi;
    return w;
  }();
  return grid;
}

using Method = FrequencyResponseEvaluator::Method;

void evaluator_sweep(benchmark::State& state, const StateSpace& sys, Method method) {
  const FrequencyResponseEvaluator evaluator(sys, method);
  Eigen::MatrixXcd out(sys.num_outputs(), sys.num_inputs());
  const auto& w = grid_rad_s();
  for (auto _ : state) {
    for (double wi : w) {
      evaluator.at_rad_s(wi, out);
      benchmark::DoNotOptimize(out.data());
      benchmark::ClobberMemory();
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(w.size()));
  state.SetLabel(plant().label);
}

// Setup included: the tuner rebuilds the closed loop for every parameter set.
void evaluator_sweep_with_setup(benchmark::State& state, const StateSpace& sys, Method method) {
  Eigen::MatrixXcd out(sys.num_outputs(), sys.num_inputs());
  const auto& w = grid_rad_s();
  for (auto _ : state) {
    const FrequencyResponseEvaluator evaluator(sys, method);
    for (double wi : w) {
      evaluator.at_rad_s(wi, out);
      benchmark::DoNotOptimize(out.data());
      benchmark::ClobberMemory();
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(w.size()));
  state.SetLabel(plant().label);
}

void dense_sweep(benchmark::State& state, const StateSpace& sys) {
  const auto& w = grid_rad_s();
  for (auto _ : state) {
    for (double wi : w) {
      Eigen::MatrixXcd out = frequency_response_dense(sys, wi);
      benchmark::DoNotOptimize(out.data());
      benchmark::ClobberMemory();
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(w.size()));
  state.SetLabel(plant().label);
}

void BM_Modal_Discrete(benchmark::State& state) {
  evaluator_sweep(state, plant().discrete, Method::kAuto);
}
void BM_Modal_Continuous(benchmark::State& state) {
  evaluator_sweep(state, plant().continuous, Method::kAuto);
}
void BM_ModalWithSetup_Discrete(benchmark::State& state) {
  evaluator_sweep_with_setup(state, plant().discrete, Method::kAuto);
}
void BM_Hessenberg_Discrete(benchmark::State& state) {
  evaluator_sweep(state, plant().discrete, Method::kHessenberg);
}
void BM_Hessenberg_Continuous(benchmark::State& state) {
  evaluator_sweep(state, plant().continuous, Method::kHessenberg);
}
void BM_HessenbergWithSetup_Discrete(benchmark::State& state) {
  evaluator_sweep_with_setup(state, plant().discrete, Method::kHessenberg);
}
void BM_Dense_Discrete(benchmark::State& state) { dense_sweep(state, plant().discrete); }
void BM_Dense_Continuous(benchmark::State& state) { dense_sweep(state, plant().continuous); }

BENCHMARK(BM_Modal_Discrete)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_Modal_Continuous)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_ModalWithSetup_Discrete)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_Hessenberg_Discrete)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_Hessenberg_Continuous)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_HessenbergWithSetup_Discrete)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_Dense_Discrete)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_Dense_Continuous)->Unit(benchmark::kNanosecond);

}  // namespace
}  // namespace aerotune

BENCHMARK_MAIN();
