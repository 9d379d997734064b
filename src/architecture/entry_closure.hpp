// Selected entries (o, i) of the closed loop, once the closure has been
// solved for X = M^-1 U_v (M = I - U_y P): an output o reads
//   R_mv(o, i) + (R_my P)(o, :) X(:, i),
// a measured plant input u_t is X(t, i) itself (u = U_v v + U_y P u gives
// X = U_v + U_y P X), and an output whose row has no y column is R_mv(o, i),
// with no closure. Both evaluation paths close their entries here, each
// with its own access to the rows and to X, so they share the arithmetic
// and its order.
#pragma once

#include <Eigen/Dense>
#include <utility>
#include <vector>

#include "architecture/controller_program.hpp"
#include "kernels/complex_arithmetic.hpp"

namespace aerotune::frequency_detail {

class EntryClosure {
 public:
  explicit EntryClosure(const ControllerProgram& program);

  // Checks a request's entries (InputError for one outside the transfer)
  // and sets x_columns() to the columns of X they read (an output that sees
  // no plant reads none).
  void select(const std::vector<std::pair<int, int>>& entries);
  const std::vector<int>& x_columns() const { return x_columns_; }

  // Every requested entry of one model: value(e) is the row value at
  // pattern entry e, x(j, i) is X(j, i), p the plant response, and
  // out(e, v) receives entry e's value.
  template <class Value, class X, class Out>
  void close(const Eigen::MatrixXcd& p, const std::vector<std::pair<int, int>>& entries,
             const Value& value, const X& x, const Out& out);

 private:
  const ControllerProgram& program_;
  // Per measured signal R_my P (1 x nu), and the close() call that last
  // filled its row.
  Eigen::MatrixXcd w_rows_;
  std::vector<long long> w_stamp_;
  long long calls_ = 0;
  std::vector<int> x_columns_;  // capacity nv
  std::vector<long long> x_column_stamp_;
};

template <class Value, class X, class Out>
void EntryClosure::close(const Eigen::MatrixXcd& p,
                         const std::vector<std::pair<int, int>>& entries, const Value& value,
                         const X& x, const Out& out) {
  using kernels::complex_mul;
  const ControllerProgram& pr = program_;
  ++calls_;
  for (std::size_t e = 0; e < entries.size(); ++e) {
    const int o = entries[e].first, i = entries[e].second;
    const int t = pr.measured_input[o];
    if (t >= 0) {
      out(e, x(t, i));
      continue;
    }
    const int s = pr.measured[o];
    const int own = pr.entry(s, i);
    const cd r_i = own >= 0 ? value(own) : cd(0.0);
    if (!pr.sees_plant(s)) {
      out(e, r_i);
      continue;
    }
    if (w_stamp_[o] != calls_) {
      for (int j = 0; j < pr.nu; ++j) {
        cd w(0.0);
        for (int c = pr.y_begin[s]; c < pr.end(s); ++c) {
          w += complex_mul(value(c), p(pr.column[c] - pr.nv, j));
        }
        w_rows_(o, j) = w;
      }
      w_stamp_[o] = calls_;
    }
    cd sum = r_i;
    for (int j = 0; j < pr.nu; ++j) sum += complex_mul(w_rows_(o, j), x(j, i));
    out(e, sum);
  }
}

}  // namespace aerotune::frequency_detail
