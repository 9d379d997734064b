// Controller-block evaluation on the tuner's grid: 400 log-spaced frequencies
// from 0.01 Hz to just under Nyquist at Ts = 0.01 s. Per block type, the
// frequency response alone and the response plus every parameter derivative
// (what one gradient evaluation of the tuner asks of each block).
#include <benchmark/benchmark.h>

#include <cmath>
#include <complex>
#include <vector>

#include "aerotune/core/constants.hpp"
#include "aerotune/blocks/factory.hpp"

namespace aerotune {
namespace {

constexpr double kTs = 0.01;

const std::vector<std::complex<double>>& grid() {
  static const std::vector<std::complex<double>> z = [] {
    std::vector<std::complex<double>> points;
    const int n = 400;
    const double f0 = 0.01, f1 = 0.999 * 0.5 / kTs;
    for (int k = 0; k < n; ++k) {
      const double f = f0 * std::pow(f1 / f0, k / double(n - 1));
      points.push_back(std::polar(1.0, 2.0 * kPi * f * kTs));
    }
    return points;
  }();
  return z;
}

std::unique_ptr<Block> block_of(const std::string& type) {
  BlockSpec spec;
  spec.type = type;
  spec.name = type;
  spec.sample_time = kTs;
  return make_block(spec);
}

void BM_Response(benchmark::State& state, const std::string& type) {
  const auto block = block_of(type);
  Eigen::MatrixXcd g;
  for (auto _ : state) {
    for (const auto& z : grid()) {
      block->frequency_response(z, g);
      benchmark::DoNotOptimize(g.data());
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(grid().size()));
}

void BM_ResponseAndDerivatives(benchmark::State& state, const std::string& type) {
  const auto block = block_of(type);
  Eigen::MatrixXcd g, dg;
  for (auto _ : state) {
    for (const auto& z : grid()) {
      block->frequency_response(z, g);
      for (int p = 0; p < block->num_parameters(); ++p) {
        block->frequency_response_derivative(z, p, dg);
        benchmark::DoNotOptimize(dg.data());
      }
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(grid().size()));
}

BENCHMARK_CAPTURE(BM_Response, pid, std::string("pid"));
BENCHMARK_CAPTURE(BM_Response, feedforward, std::string("feedforward"));
BENCHMARK_CAPTURE(BM_Response, notch, std::string("notch"));
BENCHMARK_CAPTURE(BM_Response, command_filter, std::string("command_filter"));
BENCHMARK_CAPTURE(BM_ResponseAndDerivatives, pid, std::string("pid"));
BENCHMARK_CAPTURE(BM_ResponseAndDerivatives, feedforward, std::string("feedforward"));
BENCHMARK_CAPTURE(BM_ResponseAndDerivatives, notch, std::string("notch"));

}  // namespace
}  // namespace aerotune

BENCHMARK_MAIN();
