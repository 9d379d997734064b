// The largest singular value of a complex matrix (a transfer matrix at one
// frequency), the quantity an H-infinity norm is the peak of.
#pragma once

#include <Eigen/Dense>

namespace aerotune {

// sigma_max(g); 0 for an empty matrix, |g| for a row or a column, NaN
// when an entry is NaN (infinity when one is infinite). Computed
// as the root of the largest eigenvalue of the smaller Gram matrix (g g^H
// or g^H g), that eigenvalue alone (tridiagonal reduction, then Newton):
// a fraction of a Jacobi SVD's cost, and accurate to rounding relative to
// itself (the small singular values, which the Gram matrix would blur, are
// not asked for). Per-thread scratch, so a sweep does not reallocate.
double largest_singular_value(const Eigen::MatrixXcd& g);

}  // namespace aerotune
