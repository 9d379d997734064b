// Frequency responses from a spectral matrix at one frequency: the SISO and
// the conditioned MIMO solution H = Guu^-1 Guy with partial and multiple
// coherences and the normalised random error of each estimate
// (docs/identification.md, sec. 2; Bendat & Piersol, Tischler & Remple
// ch. 9). Convention of welch_spectra.hpp: G_ab = E[conj(X_a) X_b], and
// H(i, j) is the response of output j to input i.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

namespace aerotune {

struct ConditionedResponse {
  Eigen::MatrixXcd h;                  // inputs x outputs
  // Partial coherence of output j with input i, the other inputs removed
  // (conditioned spectra G_ab.r = G_ab - G_ar G_rr^-1 G_rb); with one input
  // the ordinary coherence |Gxy|^2 / (Gxx Gyy).
  Eigen::MatrixXd partial_coherence;   // inputs x outputs
  Eigen::VectorXd multiple_coherence;  // per output: Guy^H Guu^-1 Guy / Gyy
  // Normalised random error of |H(i, j)| (and, in rad, of its phase):
  // sqrt((1 - multiple) / (partial * 2 (n_d - q + 1))), q inputs; +inf
  // where n_d <= q - 1 or the partial coherence is 0.
  Eigen::MatrixXd random_error;        // inputs x outputs
  // E|dH(i, j)|^2 = 2 random_error^2 |H|^2 = (1 - multiple) G_yy.r /
  // (G_ii.r (n_d - q + 1)): finite even where |H| and the partial coherence
  // vanish together, for propagating errors (joint_input_output.hpp).
  Eigen::MatrixXd error_variance;      // inputs x outputs
};

// Conditions `outputs` on `inputs` (channel indices into g). With one input
// this is the SISO estimate. Every entry is NaN when Guu is singular (an
// input without power, two identical inputs).
ConditionedResponse condition_on_inputs(const Eigen::MatrixXcd& g, const std::vector<int>& inputs,
                                        const std::vector<int>& outputs, double averages);

// The ordinary coherence |G_ab|^2 / (G_aa G_bb) (NaN when either has no power).
double ordinary_coherence(const Eigen::MatrixXcd& g, int a, int b);

// The normalised random error sqrt(1 - g2) / (sqrt(g2) sqrt(2 n)) of a SISO
// estimate of coherence g2 from n averages (+inf for g2 = 0 or n = 0).
double siso_random_error(double coherence, double averages);

}  // namespace aerotune
