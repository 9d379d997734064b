#include "aerotune/lti/interconnect.hpp"

#include <fmt/format.h>

#include <cmath>
#include <set>
#include <string>

#include "aerotune/core/error.hpp"

namespace aerotune {

namespace {

using Eigen::MatrixXd;

double common_sample_time(const StateSpace& g1, const StateSpace& g2, const char* operation) {
  const double t1 = g1.sample_time();
  const double t2 = g2.sample_time();
  // Equal up to rounding of the same decimal (0.01 vs 1.0/100).
  if (std::abs(t1 - t2) > 1e-12 * std::max(t1, t2)) {
    throw InputError(fmt::format(
        "{}: sample times differ ({} s and {} s; 0 means continuous); discretise both "
        "systems at the same rate first",
        operation, t1, t2));
  }
  return t1;
}

// first followed by second; a name of second already taken gets "2." in front
// (repeatedly, until unique).
Channels merge_channels(const Channels& first, const Channels& second) {
  std::set<std::string> used;
  for (const auto& c : first) used.insert(c.name);
  Channels merged = first;
  for (const auto& c : second) {
    std::string name = c.name;
    while (used.count(name) != 0) name = "2." + name;
    used.insert(name);
    merged.push_back({name, c.unit});
  }
  return merged;
}

MatrixXd block_diagonal(const MatrixXd& x, const MatrixXd& y) {
  MatrixXd result = MatrixXd::Zero(x.rows() + y.rows(), x.cols() + y.cols());
  result.topLeftCorner(x.rows(), x.cols()) = x;
  result.bottomRightCorner(y.rows(), y.cols()) = y;
  return result;
}

}  // namespace

StateSpace series(const StateSpace& first, const StateSpace& second) {
  const double ts = common_sample_time(first, second, "series");
  if (first.num_outputs() != second.num_inputs()) {
    throw InputError(fmt::format(
        "series: the first system has {} outputs but the second has {} inputs",
        first.num_outputs(), second.num_inputs()));
  }
  const int n1 = first.num_states();
  const int n2 = second.num_states();
  // x1' = A1 x1 + B1 u, x2' = A2 x2 + B2 (C1 x1 + D1 u), y = C2 x2 + D2 (C1 x1 + D1 u).
  MatrixXd a = MatrixXd::Zero(n1 + n2, n1 + n2);
  a.topLeftCorner(n1, n1) = first.a();
  a.bottomLeftCorner(n2, n1) = second.b() * first.c();
  a.bottomRightCorner(n2, n2) = second.a();
  MatrixXd b(n1 + n2, first.num_inputs());
  b.topRows(n1) = first.b();
  b.bottomRows(n2) = second.b() * first.d();
  MatrixXd c(second.num_outputs(), n1 + n2);
  c.leftCols(n1) = second.d() * first.c();
  c.rightCols(n2) = second.c();
  const MatrixXd d = second.d() * first.d();
  return StateSpace(a, b, c, d, ts, merge_channels(first.states(), second.states()),
                    first.inputs(), second.outputs());
}

StateSpace parallel(const StateSpace& g1, const StateSpace& g2) {
  const double ts = common_sample_time(g1, g2, "parallel");
  if (g1.num_inputs() != g2.num_inputs() || g1.num_outputs() != g2.num_outputs()) {
    throw InputError(fmt::format(
        "parallel: the systems must have the same size, got {}x{} and {}x{} (outputs x inputs)",
        g1.num_outputs(), g1.num_inputs(), g2.num_outputs(), g2.num_inputs()));
  }
  MatrixXd b(g1.num_states() + g2.num_states(), g1.num_inputs());
  b.topRows(g1.num_states()) = g1.b();
  b.bottomRows(g2.num_states()) = g2.b();
  MatrixXd c(g1.num_outputs(), g1.num_states() + g2.num_states());
  c.leftCols(g1.num_states()) = g1.c();
  c.rightCols(g2.num_states()) = g2.c();
  return StateSpace(block_diagonal(g1.a(), g2.a()), b, c, g1.d() + g2.d(), ts,
                    merge_channels(g1.states(), g2.states()), g1.inputs(), g1.outputs());
}

StateSpace append(const StateSpace& g1, const StateSpace& g2) {
  const double ts = common_sample_time(g1, g2, "append");
  return StateSpace(block_diagonal(g1.a(), g2.a()), block_diagonal(g1.b(), g2.b()),
                    block_diagonal(g1.c(), g2.c()), block_diagonal(g1.d(), g2.d()), ts,
                    merge_channels(g1.states(), g2.states()),
                    merge_channels(g1.inputs(), g2.inputs()),
                    merge_channels(g1.outputs(), g2.outputs()));
}

StateSpace feedback(const StateSpace& g, const StateSpace& h, int sign) {
  if (sign != 1 && sign != -1) {
    throw InputError(fmt::format("feedback: sign must be +1 or -1, got {}", sign));
  }
  const double ts = common_sample_time(g, h, "feedback");
  const int m = g.num_inputs();
  const int p = g.num_outputs();
  if (h.num_inputs() != p || h.num_outputs() != m) {
    throw InputError(fmt::format(
        "feedback: G is {}x{} (outputs x inputs), so H must be {}x{}, got {}x{}", p, m, m, p,
        h.num_outputs(), h.num_inputs()));
  }
  const double s = sign;
  // u = r + s (Ch xh + Dh y), y = Cg xg + Dg u  =>  u = F (r + s Ch xh + s Dh Cg xg)
  // with F = (I - s Dh Dg)^-1, which exists exactly when I - s Dg Dh is invertible.
  const MatrixXd loop = MatrixXd::Identity(m, m) - s * h.d() * g.d();
  MatrixXd f = MatrixXd::Identity(m, m);
  if (m > 0) {
    const Eigen::PartialPivLU<MatrixXd> lu(loop);
    const double rcond = lu.rcond();
    if (!(rcond > 1e3 * Eigen::NumTraits<double>::epsilon())) {
      throw NumericalError(fmt::format(
          "feedback: algebraic loop cannot be solved, I - sign*D_G*D_H is singular "
          "(reciprocal condition number {:.3g})",
          rcond));
    }
    f = lu.inverse();
  }
  const int ng = g.num_states();
  const int nh = h.num_states();
  // Closed loop: u = F r + Kg xg + Kh xh, y = Cg xg + Dg u.
  const MatrixXd kg = s * f * h.d() * g.c();
  const MatrixXd kh = s * f * h.c();
  const MatrixXd cy_g = g.c() + g.d() * kg;
  const MatrixXd cy_h = g.d() * kh;
  MatrixXd a(ng + nh, ng + nh);
  a.topLeftCorner(ng, ng) = g.a() + g.b() * kg;
  a.topRightCorner(ng, nh) = g.b() * kh;
  a.bottomLeftCorner(nh, ng) = h.b() * cy_g;
  a.bottomRightCorner(nh, nh) = h.a() + h.b() * cy_h;
  MatrixXd b(ng + nh, m);
  b.topRows(ng) = g.b() * f;
  b.bottomRows(nh) = h.b() * g.d() * f;
  MatrixXd c(p, ng + nh);
  c.leftCols(ng) = cy_g;
  c.rightCols(nh) = cy_h;
  return StateSpace(a, b, c, g.d() * f, ts, merge_channels(g.states(), h.states()), g.inputs(),
                    g.outputs());
}

}  // namespace aerotune
