// Known discrete systems with closed-form frequency responses, and how an
// estimated response is scored against one, for the frequency-response
// tests (tests/ident/frequency_response_estimate_test.cpp and the R-50 one).
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <string>
#include <vector>

#include "aerotune/core/constants.hpp"
#include "aerotune/ident/frequency_response_estimate.hpp"
#include "aerotune/ident/noise.hpp"

namespace aerotune::testing {

// H(z) = (b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2), no feedthrough.
struct SecondOrder {
  double b1 = 0.0, b2 = 0.0, a1 = 0.0, a2 = 0.0, ts = 0.01;

  std::complex<double> response(double hz) const {
    const std::complex<double> zi = std::polar(1.0, -kTwoPi * hz * ts);
    return (b1 * zi + b2 * zi * zi) / (1.0 + a1 * zi + a2 * zi * zi);
  }
  Eigen::VectorXd filter(const Eigen::VectorXd& u) const {
    Eigen::VectorXd y = Eigen::VectorXd::Zero(u.size());
    for (Eigen::Index k = 0; k < u.size(); ++k) {
      double v = 0.0;
      if (k >= 1) v += b1 * u(k - 1) - a1 * y(k - 1);
      if (k >= 2) v += b2 * u(k - 2) - a2 * y(k - 2);
      y(k) = v;
    }
    return y;
  }
};

// Poles r exp(+-j theta) of a continuous resonance (fn Hz, zeta) sampled at
// ts, numerator b1 = b2, DC gain `gain`.
inline SecondOrder resonance(double fn_hz, double zeta, double gain, double ts) {
  const double w = kTwoPi * fn_hz;
  const double r = std::exp(-zeta * w * ts);
  const double theta = w * ts * std::sqrt(1.0 - zeta * zeta);
  SecondOrder s;
  s.ts = ts;
  s.a1 = -2.0 * r * std::cos(theta);
  s.a2 = r * r;
  s.b1 = s.b2 = 0.5 * gain * (1.0 + s.a1 + s.a2);
  return s;
}

inline Eigen::VectorXd white_noise(Eigen::Index n, double std, std::uint64_t seed) {
  GaussianNoise g(seed);
  Eigen::VectorXd v(n);
  for (Eigen::Index k = 0; k < n; ++k) v(k) = std * g.next();
  return v;
}

inline double rms(const Eigen::VectorXd& x) {
  return std::sqrt(x.squaredNorm() / static_cast<double>(x.size()));
}

// How an estimate compares with the truth at the grid points whose
// coherence exceeds `min_coherence`: ratio = |H - H_true| / (|H_true| e).
// The complex relative error has a standard deviation of about e in each
// component, so |.|/e is Rayleigh-like: ~86 % of the points within 2,
// practically all within 4.
struct Agreement {
  int points = 0;
  double within2 = 0.0;       // fraction with ratio <= 2
  double worst = 0.0;         // largest ratio
  double median_ratio = 0.0;
  double worst_hz = 0.0;
};

// `scale` multiplies the random error the ratios are taken against.
inline Agreement agreement(const FrfPair& pair, const std::vector<double>& hz,
                           const std::function<std::complex<double>(double)>& truth,
                           double min_coherence, double scale = 1.0) {
  Agreement a;
  std::vector<double> ratios;
  for (std::size_t i = 0; i < hz.size(); ++i) {
    if (!(pair.coherence[i] > min_coherence)) continue;
    const std::complex<double> t = truth(hz[i]);
    const double ratio = std::abs(pair.h[i] - t) / (std::abs(t) * scale * pair.random_error[i]);
    ratios.push_back(ratio);
    if (ratio > a.worst) {
      a.worst = ratio;
      a.worst_hz = hz[i];
    }
  }
  a.points = static_cast<int>(ratios.size());
  if (ratios.empty()) return a;
  a.within2 = static_cast<double>(std::count_if(ratios.begin(), ratios.end(),
                                                [](double r) { return r <= 2.0; })) /
              static_cast<double>(ratios.size());
  std::sort(ratios.begin(), ratios.end());
  a.median_ratio = ratios[ratios.size() / 2];
  return a;
}

// The estimate lies within its random error of the truth: enough points,
// a spread near the Rayleigh law's (86 % within 2; 0.7 leaves room for the
// windows' resolution bias, which the random error does not count, and for
// neighbouring grid points not being independent), none far outside, and
// the error not far too large either.
inline void expect_within_random_error(const Agreement& a, const std::string& what,
                                       int min_points = 10) {
  EXPECT_GE(a.points, min_points) << what;
  EXPECT_GE(a.within2, 0.7) << what << " (median ratio " << a.median_ratio << ")";
  EXPECT_LE(a.worst, 6.0) << what << " at " << a.worst_hz << " Hz";
  EXPECT_GT(a.median_ratio, 0.2) << what << ": the random error overstates the scatter";
}

}  // namespace aerotune::testing
