// The H-infinity (L-infinity) norm of a state-space system: the largest
// singular value of its frequency response over every frequency,
//   ||G||_inf = sup_w sigma_max(G(jw))        (continuous)
//             = sup_theta sigma_max(G(e^{j theta}))  (discrete, 0 <= theta <= pi),
// computed exactly (to a relative tolerance) by the level-set method of
// Boyd, Balakrishnan and Kabamba (1989) with the quadratically convergent
// update of Bruinsma and Steinbuch (1990): gamma is a singular value of
// G(jw) exactly when the Hamiltonian matrix H(gamma) has the eigenvalue jw,
// so the frequencies where sigma_max crosses gamma are read off its
// imaginary eigenvalues and the next lower bound is sigma_max at their
// midpoints; the iteration stops when H((1 + 2 tol) gamma_lb) has none. A
// discrete system is mapped to continuous time by the bilinear transform
// z = (1 + s)/(1 - s), which maps the unit circle onto the imaginary axis
// and keeps the norm (theta = 2 atan(w)). The search starts from the given
// frequencies, 0, Nyquist (discrete) or infinity (continuous) and the
// poles' frequencies, so a peak between grid points, below the lowest one
// or at an end is found. The norm of an unstable system is the L-infinity
// norm of its frequency response (finite unless a pole lies on the axis).
#pragma once

#include <vector>

#include "aerotune/lti/state_space.hpp"

namespace aerotune {

struct HinfNormOptions {
  // The norm is bracketed in [value, (1 + 2 relative_tolerance) value]
  // (dimensionless, > 0).
  double relative_tolerance = 1e-10;
  int max_iterations = 60;
};

struct HinfNorm {
  double value = 0.0;             // the norm (a lower bound within the tolerance)
  double frequency_rad_s = 0.0;   // where it is attained (rad/s; discrete: theta / Ts)
  int iterations = 0;             // Hamiltonian eigenvalue problems solved
  bool converged = false;         // false: max_iterations reached, value is a lower bound
};

// Throws InputError for an empty system or bad options, NumericalError when
// a discrete system has a pole at z = -1 or the response is not finite.
HinfNorm hinf_norm(const StateSpace& sys, const std::vector<double>& frequencies_rad_s = {},
                   const HinfNormOptions& options = {});

}  // namespace aerotune
