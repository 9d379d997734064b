// Frequency responses at the size: ten minutes of 100 Hz data, 4
// inputs x 7 outputs, 5 composite windows, 200 log-spaced frequencies
// (0.1-20 Hz), the direct MIMO method; and with 4 instruments (JIO).
#include <benchmark/benchmark.h>

#include <Eigen/Dense>

#include "aerotune/ident/excitation.hpp"
#include "aerotune/ident/frequency_response_estimate.hpp"
#include "aerotune/ident/noise.hpp"

namespace {

constexpr double kTs = 0.01;

// Independent GBN on four inputs; each output a different first-order mix
// of them plus white noise; the GBN also serve as instruments.
const aerotune::FrfData& data() {
  static const aerotune::FrfData d = [] {
    aerotune::ExcitationOptions o;
    o.kind = aerotune::ExcitationKind::kGbn;
    o.from_hz = 0.1;
    o.to_hz = 20.0;
    o.duration_s = 600.0;
    o.amplitude = {0.1};
    const aerotune::Excitation e = aerotune::make_excitation({"a", "b", "c", "d"}, o);
    const Eigen::Index n = e.signals.rows();
    Eigen::MatrixXd m(n, 4 + 7 + 4);
    m.leftCols(4) = e.signals;
    aerotune::GaussianNoise noise(3);
    for (int j = 0; j < 7; ++j) {
      const double pole = 0.9 + 0.01 * j;
      double state = 0.0;
      for (Eigen::Index k = 0; k < n; ++k) {
        state = pole * state + (1.0 - pole) * (e.signals(k, j % 4) + 0.5 * e.signals(k, (j + 1) % 4));
        m(k, 4 + j) = state + 0.001 * noise.next();
      }
    }
    m.rightCols(4) = e.signals;
    aerotune::FrfData out;
    out.sample_time = kTs;
    out.inputs = {"a", "b", "c", "d"};
    out.outputs = {"y1", "y2", "y3", "y4", "y5", "y6", "y7"};
    out.records.push_back(m);
    return out;
  }();
  return d;
}

aerotune::FrfOptions options() {
  aerotune::FrfOptions o;
  o.from_hz = 0.1;
  o.to_hz = 20.0;
  o.points = 200;
  o.windows = 5;
  return o;
}

void BM_FrfMimo(benchmark::State& state) {
  aerotune::FrfData d = data();
  for (Eigen::MatrixXd& m : d.records) m = m.leftCols(11).eval();
  for (auto _ : state) benchmark::DoNotOptimize(aerotune::estimate_frequency_responses(d, options()));
}
BENCHMARK(BM_FrfMimo)->Unit(benchmark::kMillisecond);

void BM_FrfJio(benchmark::State& state) {
  aerotune::FrfData d = data();
  d.instruments = {"ra", "rb", "rc", "rd"};
  for (auto _ : state) benchmark::DoNotOptimize(aerotune::estimate_frequency_responses(d, options()));
}
BENCHMARK(BM_FrfJio)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
