#include "aerotune/goals/variance_goal.hpp"

#include <fmt/format.h>

#include <cmath>

#include "aerotune/core/error.hpp"
#include "aerotune/goals/goal_context.hpp"
#include "goals/pieces.hpp"

namespace aerotune {

namespace {

// sum_k A^k M A^kT by doubling; false when it does not converge.
bool stein_sum(const Eigen::MatrixXd& a, const Eigen::MatrixXd& m, Eigen::MatrixXd& p) {
  p = m;
  Eigen::MatrixXd ak = a;
  for (int it = 0; it < 64; ++it) {
    const Eigen::MatrixXd next = p + ak * p * ak.transpose();
    const double change = (next - p).cwiseAbs().maxCoeff();
    p = next;
    if (!p.allFinite()) return false;
    if (change <= 1e-17 * std::max(1.0, p.cwiseAbs().maxCoeff())) return true;
    ak = ak * ak;
    if (ak.cwiseAbs().maxCoeff() == 0.0) return true;
  }
  return false;
}

class VarianceGoal final : public Goal {
 public:
  VarianceGoal(const VarianceGoalConfig& config, const Architecture& architecture)
      : Goal(config.common.name.empty() ? "variance" : config.common.name, config.common.hard,
             resolve_models(config.common, architecture)),
        config_(config) {
    const std::string pre = location_prefix(config.common.location) + "variance: ";
    if (config.inputs.empty() || config.outputs.empty()) throw InputError(pre + "needs inputs and outputs");
    check_signals(config.inputs, architecture, config.common.location);
    check_signals(config.outputs, architecture, config.common.location);
    if (!(config.input_variance > 0.0) || !std::isfinite(config.input_variance)) {
      throw InputError(fmt::format("{}input_variance must be > 0 (got {})", pre, config.input_variance));
    }
    if (!(config.max_variance > 0.0) || !std::isfinite(config.max_variance)) {
      throw InputError(fmt::format("{}max_variance must be > 0 (got {})", pre, config.max_variance));
    }
  }

  std::string kind() const override { return "variance"; }
  int pieces_per_model() const override { return 1; }

  void evaluate(GoalContext& context, bool gradient, std::vector<GoalValue>& out) const override {
    const int handle = context.time_request(config_.inputs, config_.outputs, 1);
    const int np = context.num_tunables();
    const double scale = config_.input_variance / config_.max_variance;
    out.resize(models().size());
    for (std::size_t mi = 0; mi < models().size(); ++mi) {
      GoalValue& v = out[mi];
      v.model = models()[mi];
      v.pieces.resize(1);
      const ClosedLoopModel& cl = context.closed_loop(v.model, gradient);
      const std::vector<int>& rows = context.time_outputs(handle);
      const std::vector<int>& cols = context.time_inputs(handle);
      const StateSpace& sys = cl.system;
      const Eigen::Index n = sys.num_states();
      Eigen::MatrixXd b(n, cols.size()), c(rows.size(), n), d(rows.size(), cols.size());
      for (std::size_t q = 0; q < cols.size(); ++q) b.col(q) = sys.b().col(cols[q]);
      for (std::size_t r = 0; r < rows.size(); ++r) {
        c.row(r) = sys.c().row(rows[r]);
        for (std::size_t q = 0; q < cols.size(); ++q) d(r, q) = sys.d()(rows[r], cols[q]);
      }
      Eigen::MatrixXd p, q;
      GoalPiece& piece = v.pieces[0];
      if (!stein_sum(sys.a(), b * b.transpose(), p) ||
          (gradient && !stein_sum(sys.a().transpose(), c.transpose() * c, q))) {
        // An unstable closed loop: the output variance is unbounded.
        goals_detail::set_not_finite(piece, np);
        goals_detail::finish_value(v);
        v.where = "the closed loop is unstable: the variance is unbounded";
        v.frequency_hz = std::numeric_limits<double>::quiet_NaN();
        continue;
      }
      piece.value = scale * ((c * p * c.transpose()).trace() + d.squaredNorm());
      piece.active = true;
      piece.gradient.setZero(np);
      if (gradient) {
        const Eigen::MatrixXd qap = q * sys.a() * p, qb = q * b, cp = c * p;
        for (int j = 0; j < np; ++j) {
          const RealizationDerivative& der = cl.derivatives.derivatives[j];
          double s = (der.da.array() * qap.array()).sum();
          for (std::size_t k = 0; k < cols.size(); ++k) {
            s += der.db.col(cols[k]).dot(qb.col(k));
            for (std::size_t r = 0; r < rows.size(); ++r) s += der.dd(rows[r], cols[k]) * d(r, k);
          }
          for (std::size_t r = 0; r < rows.size(); ++r) s += der.dc.row(rows[r]).dot(cp.row(r));
          piece.gradient(j) = 2.0 * scale * s;
        }
      }
      goals_detail::finish_value(v);
      v.where = fmt::format("variance {:.4g}", piece.value * config_.max_variance);
      v.frequency_hz = std::numeric_limits<double>::quiet_NaN();
    }
  }

 private:
  VarianceGoalConfig config_;
};

}  // namespace

std::unique_ptr<Goal> make_variance_goal(const VarianceGoalConfig& config,
                                         const Architecture& architecture) {
  return std::make_unique<VarianceGoal>(config, architecture);
}

}  // namespace aerotune
