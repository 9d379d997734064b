#include "aerotune/goals/controller_poles_goal.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"
#include "aerotune/goals/goal_context.hpp"
#include "goals/pieces.hpp"
#include "goals/pole_measures.hpp"

namespace aerotune {

namespace {

using Complex = std::complex<double>;
using goals_detail::PoleMeasure;
using goals_detail::PoleMeasureSpec;

class ControllerPolesGoal final : public Goal {
 public:
  ControllerPolesGoal(const ControllerPolesGoalConfig& config, const Architecture& architecture)
      : Goal(config.common.name.empty() ? "controller_poles" : config.common.name,
             config.common.hard, resolve_models(config.common, architecture)),
        config_(config) {
    const std::string pre = location_prefix(config.common.location) + "controller_poles: ";
    const Diagram& d = architecture.diagram();
    const std::vector<int> tunables = architecture.tunable_parameters();
    const auto a_is_tunable = [&](int b) {
      for (int t : tunables) {
        const ParameterRef& ref = architecture.parameter_ref(t);
        if (ref.block == b && !d.blocks[b].block->realization_derivative(ref.local).da.isZero(0.0)) {
          return true;
        }
      }
      return false;
    };
    std::vector<std::string> names;
    for (const auto& inst : d.blocks) names.push_back(inst.block->name());
    if (config.blocks.empty()) {
      for (std::size_t b = 0; b < d.blocks.size(); ++b) {
        if (a_is_tunable(static_cast<int>(b))) blocks_.push_back(static_cast<int>(b));
      }
      if (blocks_.empty()) throw InputError(pre + "no block has a state matrix that depends on a tunable parameter");
    } else {
      for (const std::string& name : config.blocks) {
        const auto it = std::find(names.begin(), names.end(), name);
        if (it == names.end()) {
          throw InputError(fmt::format("{}unknown block '{}'{}", pre, name, did_you_mean(name, names)));
        }
        const int b = static_cast<int>(it - names.begin());
        if (d.blocks[b].block->num_states() == 0) {
          throw InputError(fmt::format("{}block '{}' has no states (no poles)", pre, name));
        }
        blocks_.push_back(b);
      }
    }
    if (!std::isnan(config.min_decay)) {
      if (!std::isfinite(config.min_decay)) throw InputError(pre + "min_decay must be finite");
      if (!(config.decay_scale > 0.0) || !std::isfinite(config.decay_scale)) {
        throw InputError(fmt::format("{}decay_scale must be > 0 (got {})", pre, config.decay_scale));
      }
      specs_.push_back({PoleMeasure::kDecay, config.min_decay, config.decay_scale});
    }
    if (!std::isnan(config.min_damping)) {
      if (!(config.min_damping >= -1.0 && config.min_damping <= 1.0)) {
        throw InputError(fmt::format("{}min_damping must be in [-1, 1] (got {})", pre, config.min_damping));
      }
      specs_.push_back({PoleMeasure::kDamping, config.min_damping, 1.0});
    }
    if (!std::isnan(config.max_frequency_rad_s)) {
      if (!(config.max_frequency_rad_s > 0.0) || !std::isfinite(config.max_frequency_rad_s)) {
        throw InputError(fmt::format("{}max_frequency must be > 0 (got {})", pre, config.max_frequency_rad_s));
      }
      specs_.push_back({PoleMeasure::kFrequency, config.max_frequency_rad_s, 1.0});
    }
    if (specs_.empty()) throw InputError(pre + "set at least one of min_decay, min_damping, max_frequency_hz");
    if (config.poles < 1) throw InputError(fmt::format("{}poles must be >= 1 (got {})", pre, config.poles));
  }

  std::string kind() const override { return "controller_poles"; }
  int pieces_per_model() const override { return config_.poles * static_cast<int>(specs_.size()); }

  void evaluate(GoalContext& context, bool gradient, std::vector<GoalValue>& out) const override {
    static const char* const kNames[] = {"decay", "damping", "frequency"};
    const Architecture& arch = context.architecture();
    const std::vector<int>& tunables = context.tunables();
    const int np = context.num_tunables();
    const double ts = context.sample_time();
    // Every pole of the blocks, with dz/d tunables.
    struct Pole {
      Complex z, s;
      Eigen::VectorXcd dz;
      int block;
    };
    std::vector<Pole> poles;
    for (int b : blocks_) {
      const Block& blk = *arch.diagram().blocks[b].block;
      const Eigen::MatrixXd& a = blk.realization().a();
      const Eigen::EigenSolver<Eigen::MatrixXd> es(a, true);
      const Eigen::MatrixXcd v = es.eigenvectors();
      const Eigen::VectorXcd z = es.eigenvalues();
      Eigen::MatrixXcd w;  // left eigenvectors: rows of V^-1
      const Eigen::FullPivLU<Eigen::MatrixXcd> lu(v);
      const bool invertible = lu.isInvertible() && lu.rcond() > 1e-10;
      if (invertible) w = lu.inverse();
      for (Eigen::Index i = 0; i < z.size(); ++i) {
        if (z(i).imag() < -1e-7 * std::max(1.0, std::abs(z(i))) || std::abs(z(i)) < 1e-12) continue;
        Pole p{z(i), std::log(z(i)) / ts, Eigen::VectorXcd::Zero(np), b};
        if (gradient && invertible) {
          for (int j = 0; j < np; ++j) {
            const ParameterRef& ref = arch.parameter_ref(tunables[j]);
            if (ref.block != b) continue;
            const Eigen::MatrixXd& da = blk.realization_derivative(ref.local).da;
            p.dz(j) = (w.row(i) * da.cast<Complex>() * v.col(i))(0);
          }
        }
        poles.push_back(std::move(p));
      }
    }
    out.resize(models().size());
    for (std::size_t mi = 0; mi < models().size(); ++mi) {
      GoalValue& v = out[mi];
      v.model = models()[mi];
      v.pieces.resize(pieces_per_model());
      double best = -std::numeric_limits<double>::infinity();
      for (std::size_t s = 0; s < specs_.size(); ++s) {
        std::vector<std::pair<double, int>> order;
        for (std::size_t i = 0; i < poles.size(); ++i) {
          order.push_back({goals_detail::measure_value(specs_[s], poles[i].s), static_cast<int>(i)});
        }
        std::stable_sort(order.begin(), order.end(),
                         [](const auto& x, const auto& y) { return x.first > y.first; });
        if (!order.empty() && order[0].first > best) {
          best = order[0].first;
          const Pole& p = poles[order[0].second];
          v.where = fmt::format("{}: {} pole {:.4g}{:+.4g}i 1/s", kNames[static_cast<int>(specs_[s].measure)],
                                arch.diagram().blocks[p.block].block->name(), p.s.real(), p.s.imag());
        }
        goals_detail::fill_top_pieces(
            config_.poles, np, static_cast<int>(order.size()), gradient,
            v.pieces.data() + s * config_.poles, [&](int i) { return order[i].first; },
            [&](int i, Eigen::VectorXd& g) {
              const Pole& p = poles[order[i].second];
              const Complex mg = goals_detail::measure_gradient(specs_[s], p.s);
              for (int j = 0; j < np; ++j) g(j) = (std::conj(mg) * (p.dz(j) / (p.z * ts))).real();
            });
      }
      goals_detail::finish_value(v);
      v.frequency_hz = std::numeric_limits<double>::quiet_NaN();
    }
  }

 private:
  ControllerPolesGoalConfig config_;
  std::vector<int> blocks_;
  std::vector<PoleMeasureSpec> specs_;
};

}  // namespace

std::unique_ptr<Goal> make_controller_poles_goal(const ControllerPolesGoalConfig& config,
                                                 const Architecture& architecture) {
  return std::make_unique<ControllerPolesGoal>(config, architecture);
}

}  // namespace aerotune
