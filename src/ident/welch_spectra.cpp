#include "aerotune/ident/welch_spectra.hpp"

#include <cmath>
#include <complex>
#include <map>

#include "aerotune/core/constants.hpp"

namespace aerotune {

namespace {

// Frequencies per matrix product: keeps the window-and-twiddle matrix
// (L x 2 chunk) in a few MB for the longest windows.
constexpr int kFrequencyChunk = 32;
// exp(-j theta n) advanced by one rotation per sample and recomputed
// exactly every kAnchor samples: rounding stays ~kAnchor eps.
constexpr int kAnchor = 64;

Eigen::VectorXd hann(int samples) {
  Eigen::VectorXd w(samples);
  for (int n = 0; n < samples; ++n) w(n) = 0.5 * (1.0 - std::cos(kTwoPi * n / samples));
  return w;
}

// Segments of a record: enough, at most `hop` apart, to cover it from its
// first sample to its last (a sweep's highest frequencies are at its end).
int segments_in(Eigen::Index rows, const WelchWindow& window) {
  if (rows < window.samples) return 0;
  const Eigen::Index spare = rows - window.samples;
  return static_cast<int>((spare + window.hop - 1) / window.hop) + 1;
}

// Start of segment k of `count`, spread evenly over the record.
Eigen::Index segment_start(Eigen::Index rows, const WelchWindow& window, int k, int count) {
  if (count <= 1) return 0;
  const Eigen::Index spare = rows - window.samples;
  return (spare * k + (count - 1) / 2) / (count - 1);
}

// Columns i (cos) and chunk + i (-sin) of w(n) exp(-j 2 pi f_i T n).
void fill_twiddles(const Eigen::VectorXd& w, double ts, const std::vector<double>& f, int first,
                   int count, Eigen::MatrixXd& e) {
  const int samples = static_cast<int>(w.size());
  e.resize(samples, 2 * count);
  for (int i = 0; i < count; ++i) {
    const double cycles_per_sample = f[static_cast<std::size_t>(first + i)] * ts;
    const std::complex<double> step = std::polar(1.0, -kTwoPi * cycles_per_sample);
    std::complex<double> z;
    for (int n = 0; n < samples; ++n) {
      if (n % kAnchor == 0) {
        const double c = cycles_per_sample * n;
        z = std::polar(1.0, -kTwoPi * (c - std::floor(c)));
      } else {
        z *= step;
      }
      e(n, i) = w(n) * z.real();
      e(n, count + i) = w(n) * z.imag();
    }
  }
}

}  // namespace

void detrend_columns(Eigen::MatrixXd& record) {
  const Eigen::Index n = record.rows();
  if (n < 2) {
    record.setZero();
    return;
  }
  // Centred sample index: the line's two coefficients decouple.
  const double mid = 0.5 * static_cast<double>(n - 1);
  double sxx = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) sxx += (k - mid) * (k - mid);
  for (Eigen::Index c = 0; c < record.cols(); ++c) {
    const double mean = record.col(c).mean();
    double sxy = 0.0;
    for (Eigen::Index k = 0; k < n; ++k) sxy += (k - mid) * (record(k, c) - mean);
    const double slope = sxy / sxx;
    for (Eigen::Index k = 0; k < n; ++k) record(k, c) -= mean + slope * (k - mid);
  }
}

double welch_effective_averages(const WelchWindow& window, Eigen::Index rows) {
  const int k = segments_in(rows, window);
  if (k == 0) return 0.0;
  // var / var_1 = (1 / K^2) sum_k sum_l rho(s_l - s_k)^2, rho of the shift.
  const Eigen::VectorXd w = hann(window.samples);
  const double energy = w.squaredNorm();
  std::map<Eigen::Index, double> rho2;
  double sum = static_cast<double>(k);
  for (int a = 0; a < k; ++a) {
    const Eigen::Index sa = segment_start(rows, window, a, k);
    for (int b = a + 1; b < k; ++b) {
      const Eigen::Index shift = segment_start(rows, window, b, k) - sa;
      if (shift >= window.samples) break;
      auto it = rho2.find(shift);
      if (it == rho2.end()) {
        const Eigen::Index overlap = window.samples - shift;
        const double rho = w.head(overlap).dot(w.tail(overlap)) / energy;
        it = rho2.emplace(shift, rho * rho).first;
      }
      sum += 2.0 * it->second;
    }
  }
  return static_cast<double>(k) * k / sum;
}

CrossSpectra welch_cross_spectra(const std::vector<Eigen::MatrixXd>& records, double ts,
                                 const WelchWindow& window,
                                 const std::vector<double>& frequencies_hz) {
  CrossSpectra out;
  out.frequencies_hz = frequencies_hz;
  const int nf = static_cast<int>(frequencies_hz.size());
  const Eigen::Index channels = records.empty() ? 0 : records.front().cols();
  out.g.assign(static_cast<std::size_t>(nf), Eigen::MatrixXcd::Zero(channels, channels));
  double inverse_variance = 0.0;  // sum_r K_r^2 / n_r, for the combined n_d
  for (const Eigen::MatrixXd& r : records) {
    const int k = segments_in(r.rows(), window);
    if (k == 0) continue;
    out.segments += k;
    inverse_variance += static_cast<double>(k) * k / welch_effective_averages(window, r.rows());
  }
  if (out.segments == 0) return out;
  out.effective_averages = static_cast<double>(out.segments) * out.segments / inverse_variance;

  const Eigen::VectorXd w = hann(window.samples);
  const double scale = 2.0 * ts / (w.squaredNorm() * out.segments);
  Eigen::MatrixXd e, segments;
  std::vector<Eigen::MatrixXd> y(static_cast<std::size_t>(channels));
  Eigen::MatrixXcd x;
  for (int first = 0; first < nf; first += kFrequencyChunk) {
    const int count = std::min(kFrequencyChunk, nf - first);
    fill_twiddles(w, ts, frequencies_hz, first, count, e);
    for (const Eigen::MatrixXd& r : records) {
      const int k = segments_in(r.rows(), window);
      if (k == 0) continue;
      segments.resize(window.samples, k);
      for (Eigen::Index c = 0; c < channels; ++c) {
        for (int s = 0; s < k; ++s)
          segments.col(s) = r.col(c).segment(segment_start(r.rows(), window, s, k), window.samples);
        y[static_cast<std::size_t>(c)].noalias() = e.transpose() * segments;
      }
      x.resize(channels, k);
      for (int i = 0; i < count; ++i) {
        for (Eigen::Index c = 0; c < channels; ++c) {
          const Eigen::MatrixXd& yc = y[static_cast<std::size_t>(c)];
          for (int s = 0; s < k; ++s) x(c, s) = {yc(i, s), yc(count + i, s)};
        }
        out.g[static_cast<std::size_t>(first + i)].noalias() += x.conjugate() * x.transpose();
      }
    }
  }
  for (Eigen::MatrixXcd& g : out.g) g *= scale;
  return out;
}

}  // namespace aerotune
