// Auto- and cross-spectra of several channels by Welch's method (segment
// averaging, Hann window, overlap), evaluated exactly at arbitrary
// frequencies (docs/identification.md, sec. 2).
//
// Each record is cut into segments of L samples, as many as cover it from
// its first sample to its last with starts at most D apart, spread evenly
// (segments never span two records). With the periodic Hann window
// w(n) = (1 - cos(2 pi n / L)) / 2 and X_a,k(f) = sum_n w(n) x_a(s_k + n)
// exp(-2 pi j f n T), the spectral matrix is
//   G_ab(f) = 2 T / (sum_n w(n)^2) * mean_k conj(X_a,k(f)) X_b,k(f)
// (one-sided density: the autospectrum of a unit-variance white sequence is
// 2 T). The DFT at the requested frequencies is one matrix product per
// channel and record (segments x window-and-twiddle matrix): exact at every
// frequency, cost proportional to samples x frequencies.
#pragma once

#include <Eigen/Dense>
#include <vector>

namespace aerotune {

struct WelchWindow {
  int samples = 0;  // L (>= 2)
  int hop = 0;      // D, the most samples between segment starts (1 <= D <= L)
};

struct CrossSpectra {
  std::vector<double> frequencies_hz;
  // g[i](a, b) = G_ab at frequencies_hz[i], channels in the records' column order.
  std::vector<Eigen::MatrixXcd> g;
  int segments = 0;  // over every record
  // Independent averages n_d equivalent to the overlapped segments (Welch
  // 1967): per record K^2 / sum_k sum_l rho(s_l - s_k)^2, rho the window's
  // normalised overlap correlation at the shift between two segment starts;
  // records combined as the segment-weighted mean they enter. 0 when no
  // segment fits.
  double effective_averages = 0.0;
};

// Subtracts from every column its least-squares straight line in the sample
// index (per record: each record is flown from its own trim).
void detrend_columns(Eigen::MatrixXd& record);

// G at `frequencies_hz` from records (samples x channels, one sample time
// ts, every record the same columns). A record shorter than the window
// contributes nothing. No allocation per frequency beyond the result.
CrossSpectra welch_cross_spectra(const std::vector<Eigen::MatrixXd>& records, double ts,
                                 const WelchWindow& window,
                                 const std::vector<double>& frequencies_hz);

// n_d of one record of `rows` samples (see CrossSpectra).
double welch_effective_averages(const WelchWindow& window, Eigen::Index rows);

}  // namespace aerotune
