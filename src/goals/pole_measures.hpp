// Per-pole measures of the closed loop, shared by the poles and stability
// goals. Each closed-loop eigenvalue z (one per conjugate pair: Im z >= 0)
// is mapped to its equivalent continuous pole s = log(z) / Ts (principal
// log, as MATLAB's damp) and measured:
//   decay:      1 + (Re s + min_decay) / decay_scale     (<= 1: -Re s >= min_decay)
//   damping:    1 + (min_damping - zeta),  zeta = -Re s / |s|
//   frequency:  |s| / max_frequency
// Poles at the origin of the z-plane (|z| < 1e-12: pure delays, s = -inf)
// are never binding and are left out. Gradients by first-order eigenvalue
// perturbation, z' = w^H A' v / (w^H v) (right and left eigenvectors),
// assuming a simple eigenvalue: at a repeated or defective one the
// derivative does not exist and the piece's gradient is zero. A defective
// eigenvalue (e.g. a critically damped command filter's double pole) is
// also only computed to about sqrt(machine epsilon); such poles are
// usually fixed and far from binding.
#pragma once

#include <complex>

#include "aerotune/goals/goal.hpp"
#include "aerotune/goals/goal_context.hpp"

namespace aerotune::goals_detail {

enum class PoleMeasure { kDecay, kDamping, kFrequency };

struct PoleMeasureSpec {
  PoleMeasure measure = PoleMeasure::kDecay;
  double bound = 0.0;  // min_decay (1/s), min_damping, or max_frequency (rad/s)
  double scale = 1.0;  // decay_scale (1/s), decay only
};

struct WorstPole {
  double value = 0.0;
  std::complex<double> s = 0.0;  // equivalent continuous pole (1/s)
  bool found = false;
};

// The measure of equivalent continuous pole s, and its gradient g as the
// real linear map ds -> Re(conj(g) ds).
double measure_value(const PoleMeasureSpec& spec, std::complex<double> s);
std::complex<double> measure_gradient(const PoleMeasureSpec& spec, std::complex<double> s);

// The k largest measure values over the poles of `model`, into pieces[0..k).
WorstPole pole_pieces(GoalContext& context, int model, const PoleMeasureSpec& spec, int k,
                      bool gradient, GoalPiece* pieces);

}  // namespace aerotune::goals_detail
