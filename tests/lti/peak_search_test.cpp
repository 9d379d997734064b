// Peak search: refined maxima against closed forms and coarse grids.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include "aerotune/core/error.hpp"
#include "aerotune/lti/peak_search.hpp"

namespace aerotune {
namespace {

std::vector<double> log_grid(double w0, double w1, int n) {
  std::vector<double> w(n);
  for (int i = 0; i < n; ++i) w[i] = w0 * std::pow(w1 / w0, static_cast<double>(i) / (n - 1));
  return w;
}

double db(double x) { return 20 * std::log10(x); }

TEST(PeakSearch, LightlyDampedResonanceOnACoarseGrid) {
  // |1 / (s^2 + 2 zeta s + 1)| peaks at w = sqrt(1 - 2 zeta^2) with
  // 1 / (2 zeta sqrt(1 - zeta^2)).
  const double zeta = 0.01;
  const FrequencyResponseFunction resonance = [zeta](double w) {
    const std::complex<double> s(0.0, w);
    return 1.0 / (s * s + 2 * zeta * s + 1.0);
  };
  const std::vector<double> grid = log_grid(0.1, 10, 50);
  const FrequencyPeak peak = find_max_magnitude(resonance, grid);
  const double expected = 1 / (2 * zeta * std::sqrt(1 - zeta * zeta));
  EXPECT_LT(std::abs(peak.value - expected) / expected, 1e-10);
  EXPECT_LT(std::abs(peak.frequency_rad_s - std::sqrt(1 - 2 * zeta * zeta)), 1e-6);
  EXPECT_GT(peak.evaluations, 0);

  // The grid alone misses the peak by far more than 0.01 dB: the
  // refinement is what makes the check above pass.
  double grid_max = 0;
  for (double w : grid) grid_max = std::max(grid_max, std::abs(resonance(w)));
  EXPECT_GT(db(expected) - db(grid_max), 0.01);
}

TEST(PeakSearch, EveryLocalPeakIsFoundAndRefined) {
  // Two bumps in log-frequency, heights 2 at w = 1.3 and 3 at w = 13, off the grid.
  const FrequencyValueFunction f = [](double w) {
    const double a = std::log(w / 1.3), b = std::log(w / 13.0);
    return 2 * std::exp(-a * a / 0.05) + 3 * std::exp(-b * b / 0.05);
  };
  const std::vector<FrequencyPeak> peaks = find_peaks(f, log_grid(0.1, 100, 40));
  std::vector<FrequencyPeak> real_peaks;
  for (const FrequencyPeak& p : peaks) {
    if (p.value > 0.5) real_peaks.push_back(p);
  }
  ASSERT_EQ(real_peaks.size(), 2u);
  EXPECT_NEAR(real_peaks[0].frequency_rad_s, 1.3, 1e-6);
  EXPECT_NEAR(real_peaks[0].value, 2.0, 1e-12);
  EXPECT_NEAR(real_peaks[1].frequency_rad_s, 13.0, 1e-5);
  EXPECT_NEAR(real_peaks[1].value, 3.0, 1e-12);
  const FrequencyPeak top = largest_peak(peaks);
  EXPECT_EQ(top.value, real_peaks[1].value);
  EXPECT_TRUE(std::isnan(largest_peak({}).value));
}

TEST(PeakSearch, MaximumAtTheGridEndStaysThere) {
  const FrequencyValueFunction rising = [](double w) { return w / (1 + w); };
  const std::vector<double> grid = log_grid(0.1, 10, 30);
  const std::vector<FrequencyPeak> peaks = find_peaks(rising, grid);
  ASSERT_EQ(peaks.size(), 1u);
  EXPECT_EQ(peaks[0].grid_index, 29);
  EXPECT_NEAR(peaks[0].frequency_rad_s, 10.0, 1e-7);
  EXPECT_LE(peaks[0].frequency_rad_s, 10.0);
  EXPECT_NEAR(peaks[0].value, 10.0 / 11.0, 1e-9);
}

TEST(PeakSearch, PrecomputedGridValuesAreUsedAsGiven) {
  int calls = 0;
  const FrequencyValueFunction f = [&calls](double w) {
    ++calls;
    return 1.0 / (1.0 + std::pow(std::log(w / 2.0), 2));
  };
  const std::vector<double> grid = log_grid(0.1, 10, 25);
  std::vector<double> values;
  for (double w : grid) values.push_back(f(w));
  calls = 0;
  const std::vector<FrequencyPeak> peaks = find_peaks(f, grid, values);
  ASSERT_EQ(peaks.size(), 1u);
  EXPECT_EQ(calls, peaks[0].evaluations);  // only refinement evaluates f
  EXPECT_NEAR(peaks[0].frequency_rad_s, 2.0, 1e-6);
  EXPECT_NEAR(peaks[0].value, 1.0, 1e-12);
  const std::vector<FrequencyPeak> again = find_peaks(f, grid);
  EXPECT_EQ(again[0].value, peaks[0].value);
  EXPECT_EQ(again[0].frequency_rad_s, peaks[0].frequency_rad_s);
}

TEST(PeakSearch, InfiniteAndBadValues) {
  const std::vector<double> grid = {1.0, 2.0, 3.0};
  const FrequencyValueFunction pole = [](double w) {
    return w == 2.0 ? std::numeric_limits<double>::infinity() : 1.0;
  };
  const FrequencyPeak peak = largest_peak(find_peaks(pole, grid));
  EXPECT_EQ(peak.value, std::numeric_limits<double>::infinity());
  EXPECT_EQ(peak.frequency_rad_s, 2.0);

  const FrequencyValueFunction nan = [](double) { return std::nan(""); };
  EXPECT_THROW(find_peaks(nan, grid), NumericalError);
  EXPECT_THROW(find_peaks(pole, {}), InputError);
  EXPECT_THROW(find_peaks(pole, {2.0, 1.0}), InputError);
  EXPECT_THROW(find_peaks(pole, grid, std::vector<double>{1.0, 2.0}), InputError);
}

}  // namespace
}  // namespace aerotune
