// Poles, stability and steady-state gain.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <vector>

#include "aerotune/lti/state_space.hpp"

namespace aerotune {

struct Pole {
  std::complex<double> value;  // eigenvalue of A (s-plane, or z-plane when discrete)
  // Natural frequency (rad/s) and damping ratio of the equivalent continuous
  // pole s = log(z)/Ts for discrete systems (as MATLAB's damp):
  // wn = |s|, zeta = -Re(s)/|s|. A real pole has zeta = 1 (stable) or -1
  // (unstable); a pole at the origin (z = 1) has wn = 0 and zeta = 0. A
  // discrete pole at z = 0 (a pure delay) has wn = +inf and zeta = 1.
  double wn_rad_s = 0.0;
  double zeta = 0.0;
};

// Poles sorted by natural frequency, then by imaginary part (negative first).
// The eigenvalues are computed on the strongly connected blocks of A's
// pattern (state_blocks.hpp), each block's alone.
std::vector<Pole> poles(const StateSpace& sys);

// The same from eigenvalues computed elsewhere (loop_poles.hpp), of an A of
// sample time ts (0: continuous).
std::vector<Pole> poles_from_eigenvalues(const Eigen::VectorXcd& eigenvalues, double ts);

// Largest real part of the (equivalent continuous) poles, 1/s. Stability
// with decay margin: spectral_abscissa(sys) < -min_decay.
double spectral_abscissa(const StateSpace& sys);
// Largest |eigenvalue| of A (discrete systems: < 1 means stable).
double spectral_radius(const StateSpace& sys);
// The same two of poles already computed (poles(sys), sys's sample time
// ts; 0 continuous), so that one eigenvalue computation serves all three.
double spectral_abscissa(const std::vector<Pole>& poles, double ts);
double spectral_radius(const std::vector<Pole>& poles);

// Asymptotically stable with every pole's decay rate (-Re s, s the
// equivalent continuous pole) at least `min_decay` (1/s): max Re s < 0 and
// max Re s <= -min_decay. InputError for a negative or non-finite min_decay.
bool is_stable(const StateSpace& sys, double min_decay = 0.0);
// The same from poles already computed (poles(sys), sample time
// `sample_time` of sys): the same answer without another eigenvalue solve.
bool is_stable(const std::vector<Pole>& poles, double sample_time, double min_decay = 0.0);

// The poles on or outside the stability boundary (|z| >= 1 discrete, Re s
// >= 0 continuous) that input `input` excites and one of `outputs` shows:
// |w^H b| |c v| above rounding (1e-9 of |w| |b| |c| |v|), v and w the pole's
// right and left eigenvectors. Where the eigenvectors are too ill-conditioned
// to tell (a defective A), every unstable pole counts as seen. Empty for a
// stable channel: the channel's response stays bounded.
std::vector<Pole> unstable_poles_of_channel(const StateSpace& sys, int input,
                                            const std::vector<int>& outputs);

// Whether input `input` excites, and one of `outputs` shows, the pole with
// right and left eigenvectors `right`, `left` (A v = z v, w^H A = z w^H;
// any scaling): |w^H b| |c v| above 1e-9 |w| |b| |c| |v|, the rule of
// unstable_poles_of_channel.
bool channel_sees_pole(const Eigen::VectorXcd& right, const Eigen::VectorXcd& left,
                       const StateSpace& sys, int input, const std::vector<int>& outputs);

// Steady-state gain G(0) (continuous) or G(1) (discrete). Entries that are
// unbounded (a pole at s = 0 or z = 1 that reaches that channel) are +inf.
// "Reaches" is decided on the channel's minimal realisation (controllable
// then observable Krylov subspaces), with a pole counted at s = 0 / z = 1 when
// the smallest singular value of A (or I - A) is below sqrt(eps) of its
// scale (as MATLAB's minreal; a pole that close to the origin is an
// integrator to working precision).
Eigen::MatrixXd dc_gain(const StateSpace& sys);

}  // namespace aerotune
