// The band a signal actually excites, from its power spectrum (FFT).
// Private to src/ident.
#pragma once

#include <Eigen/Core>

namespace aerotune::ident_detail {

struct ExcitedBand {
  double from_hz = 0.0;
  double to_hz = 0.0;
};

// The one-sided periodogram of x (sample time ts), averaged over bands of
// 1/12 decade from 1/(record length) to Nyquist; the band excited is the
// span, edge to edge, of the bands within 20 dB of the largest. {0, 0} for
// a zero signal.
ExcitedBand excited_band(const Eigen::Ref<const Eigen::VectorXd>& x, double ts);

}  // namespace aerotune::ident_detail
