// The joint input-output (JIO) method for closed-loop data
// (docs/identification.md, sec. 2): controller feedback correlates the
// actuators with the disturbances, so Guu^-1 Guy is biased; the injected
// excitations r are not, and the responses of inputs and outputs to them
// give the bare-airframe response
//   T_ru = Grr^-1 Gru,  T_ry = Grr^-1 Gry,  H = (T_ru^H Grr T_ru)^-1 T_ru^H Grr T_ry,
// which is Gru^-1 Gry when there are as many instruments as inputs.
#pragma once

#include <Eigen/Dense>
#include <vector>

namespace aerotune {

struct JointInputOutputResponse {
  Eigen::MatrixXcd h;  // inputs x outputs
  // Multiple coherence of input i with the instruments times that of
  // output j: the share of both that the instruments explain linearly.
  Eigen::MatrixXd coherence;     // inputs x outputs
  // Normalised random error of |H(i, j)|, propagated to first order from
  // the errors of T_ru and T_ry (dH = A (dT_ry - dT_ru H), A T_ru = I, the
  // entries' errors taken independent).
  Eigen::MatrixXd random_error;  // inputs x outputs
};

// Instruments, inputs and outputs are channel indices into g (needs at
// least as many instruments as inputs). NaN entries where T_ru is
// singular (an input the instruments do not move).
JointInputOutputResponse joint_input_output(const Eigen::MatrixXcd& g,
                                            const std::vector<int>& instruments,
                                            const std::vector<int>& inputs,
                                            const std::vector<int>& outputs, double averages);

}  // namespace aerotune
