#include "ident/excitation_spectrum.hpp"

#include <cmath>
#include <complex>
#include <vector>

#include "ident/fft.hpp"

namespace aerotune::ident_detail {

ExcitedBand excited_band(const Eigen::Ref<const Eigen::VectorXd>& x, double ts) {
  const std::size_t n = static_cast<std::size_t>(x.size());
  if (n < 4 || x.cwiseAbs().maxCoeff() == 0.0) return {};
  // Zero-padded to a fast size: the periodogram's bins get closer, its
  // band averages do not change.
  const std::size_t m = fast_fft_size(n);
  std::vector<std::complex<double>> in(m, 0.0);
  for (std::size_t k = 0; k < n; ++k) in[k] = x(static_cast<Eigen::Index>(k));
  const std::vector<std::complex<double>> spectrum = fft(in, false);
  const double df = 1.0 / (static_cast<double>(m) * ts);
  const double f_first = 1.0 / (static_cast<double>(n) * ts);
  const double nyquist = 0.5 / ts;
  constexpr double kBandsPerDecade = 12.0;
  const int bands = static_cast<int>(std::ceil(kBandsPerDecade * std::log10(nyquist / f_first)));
  std::vector<double> sum(bands, 0.0);
  std::vector<int> count(bands, 0);
  for (std::size_t k = 1; 2 * k <= m; ++k) {
    const double f = static_cast<double>(k) * df;
    if (f < f_first) continue;
    const int b = std::min(bands - 1, static_cast<int>(kBandsPerDecade * std::log10(f / f_first)));
    sum[b] += std::norm(spectrum[k]);
    ++count[b];
  }
  double peak = 0.0;
  for (int b = 0; b < bands; ++b)
    if (count[b] > 0) peak = std::max(peak, sum[b] / count[b]);
  int first = -1, last = -1;
  for (int b = 0; b < bands; ++b) {
    if (count[b] == 0 || sum[b] / count[b] < 1e-2 * peak) continue;
    if (first < 0) first = b;
    last = b;
  }
  const auto edge = [&](int b) { return f_first * std::pow(10.0, b / kBandsPerDecade); };
  return {edge(first), std::min(nyquist, edge(last + 1))};
}

}  // namespace aerotune::ident_detail
