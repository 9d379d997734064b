// Pure input delays e^{-s tau} made rational for a model file: the
// [N/N] Padé approximant
//
//   e^{-x} ~ sum_k (-1)^k c_k x^k / sum_k c_k x^k,
//   c_k = (2N - k)! N! / ((2N)! k! (N - k)!),   x = s tau,
//
// realised for tau = 1 in controllable canonical form (A0, B0, C0, D0) and
// for any tau as (A0 / tau, B0 / tau, C0, D0), so that tau stays one
// named parameter of a parametric model (its uncertainty and derivatives
// carry over) and enters only divided into A and B.
#pragma once

#include <string>
#include <vector>

#include "aerotune/lti/parametric_state_space.hpp"
#include "aerotune/lti/state_space.hpp"

namespace aerotune {

// The order-N approximant of e^{-s} (1 <= N <= 8; InputError otherwise).
StateSpace pade_delay(int order);

struct InputDelay {
  int input = 0;      // the delayed input's index
  int parameter = 0;  // the parameter that is its delay (s)
  int order = 2;      // the Padé order written out
};

// The model with each listed input passed through its delay's Padé
// approximant first: N new states per delay, named "<input>_delay1" ...,
// appended after the model's own. Throws InputError for an index out of
// range, an input delayed twice or a bad order; the delay parameters'
// values must be > 0 (a divisor).
ParametricStateSpace with_pade_input_delays(const ParametricStateSpace& model,
                                            const std::vector<InputDelay>& delays);

}  // namespace aerotune
