// Composite windowing (as CIFER's COMPOSITE, Tischler & Remple ch. 8): the
// estimates of one response from several window lengths combined frequency
// by frequency by their random error, so that long windows carry the low
// frequencies (resolution) and short ones the high (more averages).
#pragma once

#include <complex>
#include <vector>

namespace aerotune {

struct WindowEstimate {
  std::complex<double> h;
  double coherence = 0.0;
  double random_error = 0.0;  // normalised, as mimo_conditioning.hpp
};

// Weights W = 1 / e^2 over the estimates with a finite response and a
// finite, positive error: h = sum W h / sum W, coherence likewise, and the
// error sum W e / sum W. The windows share their data, so their errors are
// largely correlated: the composite is credited with no more accuracy than
// its windows have (not 1 / sqrt(sum W), which would assume independence).
// An estimate with error 0 (noise-free data) is taken alone. NaN entries
// when no estimate qualifies.
WindowEstimate composite_estimate(const std::vector<WindowEstimate>& estimates);

}  // namespace aerotune
