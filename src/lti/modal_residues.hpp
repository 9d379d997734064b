// The real modal form of one block of a state-space system as residues:
// C (sI - A)^-1 B = sum over its modes of
//   N / (s - l)                             (a real pole l), or
//   ((s - u) N1 + N2) / ((s - u)^2 + v^2)   (a pair u +- j v),
// from A V = V M (M real block diagonal). Shared by the frequency-response
// evaluator and the closed-loop poles of a large plant (loop_poles.hpp).
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "aerotune/lti/frequency_response.hpp"  // ModalTerm

namespace aerotune::lti_detail {

// Appends the modes of (a, b, c) to `terms` and their residues (p x m,
// column-major, one column each) to `residues`, numbering from its
// current columns. False, with nothing appended, when cond_2 of the
// column-normalised eigenbasis exceeds `max_condition` or a number is not
// finite.
bool append_modal_residues(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                           const Eigen::MatrixXd& c, double max_condition,
                           std::vector<ModalTerm>& terms, Eigen::MatrixXd& residues);

}  // namespace aerotune::lti_detail
