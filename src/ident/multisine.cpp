#include "ident/multisine.hpp"

#include <fmt/format.h>

#include <cmath>
#include <complex>

#include "aerotune/core/constants.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/core/text.hpp"
#include "ident/fft.hpp"

namespace aerotune::ident_detail {

namespace {

// One period: sum over the harmonics of cos(2 pi k n / M + phase).
std::vector<double> synthesise(const std::vector<int>& k, const std::vector<double>& phase,
                               std::size_t m) {
  std::vector<std::complex<double>> spectrum(m, 0.0);
  for (std::size_t j = 0; j < k.size(); ++j) {
    const std::complex<double> c = std::polar(0.5, phase[j]);
    spectrum[static_cast<std::size_t>(k[j])] = c;
    spectrum[m - static_cast<std::size_t>(k[j])] = std::conj(c);
  }
  const std::vector<std::complex<double>> x = fft(spectrum, true);
  std::vector<double> out(m);
  for (std::size_t n = 0; n < m; ++n) out[n] = x[n].real();
  return out;
}

double crest(const std::vector<double>& x) {
  double peak = 0.0, sq = 0.0;
  for (const double v : x) {
    peak = std::max(peak, std::abs(v));
    sq += v * v;
  }
  return sq > 0.0 ? peak / std::sqrt(sq / static_cast<double>(x.size())) : 0.0;
}

}  // namespace

Multisines make_multisines(const ExcitationOptions& o, int groups,
                           const std::vector<double>& amplitudes) {
  const long m_long = std::lround(o.duration_s * o.rate_hz / o.periods);
  const std::size_t m = static_cast<std::size_t>(std::max(2L, m_long));
  Multisines out;
  out.period_s = static_cast<double>(m) / o.rate_hz;
  const int k_lo = std::max(1, static_cast<int>(std::ceil(o.from_hz * out.period_s - 1e-9)));
  const int k_hi = std::min(static_cast<int>((m - 1) / 2),
                            static_cast<int>(std::floor(o.to_hz * out.period_s + 1e-9)));
  const int available = std::max(0, k_hi - k_lo + 1);
  if (available < groups) {
    throw InputError(fmt::format(
        "multisine: the band {}-{} Hz holds {} harmonic(s) of 1/period = {} Hz, and {} signal(s) "
        "need at least one each; lengthen the duration or the period",
        short_number(o.from_hz), short_number(o.to_hz), available,
        short_number(1.0 / out.period_s), groups));
  }
  out.harmonics.assign(static_cast<std::size_t>(groups), {});
  for (int k = k_lo; k <= k_hi; ++k)
    out.harmonics[static_cast<std::size_t>((k - k_lo) % groups)].push_back(k);

  for (int g = 0; g < groups; ++g) {
    const std::vector<int>& k = out.harmonics[static_cast<std::size_t>(g)];
    const double n = static_cast<double>(k.size());
    std::vector<double> phase(k.size());
    for (std::size_t j = 0; j < k.size(); ++j) {
      const double i = static_cast<double>(j + 1);
      phase[j] = -kPi * i * (i - 1.0) / n;  // Schroeder, flat amplitude spectrum
    }
    std::vector<double> x = synthesise(k, phase, m);
    std::vector<double> best = x;
    double best_crest = crest(x);
    for (int it = 0; it < o.crest_iterations; ++it) {
      double peak = 0.0;
      for (const double v : x) peak = std::max(peak, std::abs(v));
      const double level = 0.9 * peak;
      std::vector<std::complex<double>> clipped(m);
      for (std::size_t s = 0; s < m; ++s) clipped[s] = std::clamp(x[s], -level, level);
      const std::vector<std::complex<double>> spectrum = fft(clipped, false);
      for (std::size_t j = 0; j < k.size(); ++j)
        phase[j] = std::arg(spectrum[static_cast<std::size_t>(k[j])]);
      x = synthesise(k, phase, m);
      const double c = crest(x);
      if (c < best_crest) {
        best_crest = c;
        best = x;
      }
    }
    double peak = 0.0;
    for (const double v : best) peak = std::max(peak, std::abs(v));
    const double a = amplitudes[static_cast<std::size_t>(g) < amplitudes.size()
                                    ? static_cast<std::size_t>(g)
                                    : 0];
    Eigen::VectorXd signal(static_cast<Eigen::Index>(m) * o.periods);
    for (int p = 0; p < o.periods; ++p)
      for (std::size_t s = 0; s < m; ++s)
        signal(static_cast<Eigen::Index>(p * static_cast<long>(m) + static_cast<long>(s))) =
            a * best[s] / peak;
    out.signals.push_back(signal);
  }
  return out;
}

}  // namespace aerotune::ident_detail
