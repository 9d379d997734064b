// Multisines with Schroeder phases and a reduced crest factor, on disjoint
// (interleaved) harmonics so that they are mutually orthogonal over a period
// (Schroeder 1970; Morelli 2003). Private to src/ident.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "aerotune/ident/excitation.hpp"

namespace aerotune::ident_detail {

struct Multisines {
  double period_s = 0.0;                   // M / rate, M samples per period
  std::vector<Eigen::VectorXd> signals;    // one per group, options.periods periods long
  std::vector<std::vector<int>> harmonics; // the multiples of 1 / period each carries
};

// The harmonics k of 1/P inside [from_hz, to_hz] (P = duration / periods)
// dealt in turn to `groups` signals; each signal equal-amplitude components,
// Schroeder's phases, then options.crest_iterations passes of clipping the
// peaks and restoring the amplitude spectrum (the phases kept from the
// clipped signal's FFT), keeping the lowest crest factor seen; scaled to
// the peak amplitudes[g]. InputError when a group gets no harmonic.
Multisines make_multisines(const ExcitationOptions& options, int groups,
                           const std::vector<double>& amplitudes);

}  // namespace aerotune::ident_detail
