#include "aerotune/ident/joint_input_output.hpp"

#include <cmath>
#include <limits>

#include "aerotune/ident/mimo_conditioning.hpp"

namespace aerotune {

JointInputOutputResponse joint_input_output(const Eigen::MatrixXcd& g,
                                            const std::vector<int>& instruments,
                                            const std::vector<int>& inputs,
                                            const std::vector<int>& outputs, double averages) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Index nu = static_cast<Eigen::Index>(inputs.size());
  const Eigen::Index ny = static_cast<Eigen::Index>(outputs.size());
  const Eigen::Index nr = static_cast<Eigen::Index>(instruments.size());
  JointInputOutputResponse out;
  out.h = Eigen::MatrixXcd::Constant(nu, ny, {kNaN, kNaN});
  out.coherence = Eigen::MatrixXd::Constant(nu, ny, kNaN);
  out.random_error = Eigen::MatrixXd::Constant(nu, ny, kNaN);
  const ConditionedResponse ru = condition_on_inputs(g, instruments, inputs, averages);
  const ConditionedResponse ry = condition_on_inputs(g, instruments, outputs, averages);
  if (!ru.h.allFinite() || !ry.h.allFinite()) return out;
  Eigen::MatrixXcd grr(nr, nr);
  for (Eigen::Index a = 0; a < nr; ++a)
    for (Eigen::Index b = 0; b < nr; ++b) grr(a, b) = g(instruments[a], instruments[b]);
  // A = (T^H Grr T)^-1 T^H Grr: H = A T_ry and A T_ru = I.
  const Eigen::MatrixXcd tw = ru.h.adjoint() * grr;
  const Eigen::FullPivLU<Eigen::MatrixXcd> lu(tw * ru.h);
  if (lu.rank() < nu) return out;
  const Eigen::MatrixXcd a = lu.solve(tw);
  out.h = a * ry.h;
  for (Eigen::Index j = 0; j < ny; ++j) {
    for (Eigen::Index i = 0; i < nu; ++i) {
      double v = 0.0;
      for (Eigen::Index r = 0; r < nr; ++r) {
        double vr = ry.error_variance(r, j);
        for (Eigen::Index b = 0; b < nu; ++b)
          vr += std::norm(out.h(b, j)) * ru.error_variance(r, b);
        v += std::norm(a(i, r)) * vr;
      }
      const double mag = std::abs(out.h(i, j));
      out.random_error(i, j) = mag > 0.0 ? std::sqrt(0.5 * v) / mag
                                         : std::numeric_limits<double>::infinity();
      out.coherence(i, j) = ru.multiple_coherence(i) * ry.multiple_coherence(j);
    }
  }
  return out;
}

}  // namespace aerotune
