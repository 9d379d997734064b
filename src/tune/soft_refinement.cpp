#include "aerotune/tune/soft_refinement.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <limits>
#include <nlopt.hpp>

#include "aerotune/core/error.hpp"
#include "aerotune/tune/tune.hpp"
#include "tune/parameter_scaling.hpp"

namespace aerotune {

namespace {

using tune_detail::VariableScaling;

// Soft and hard pieces at one point, with gradients in y, in a fixed order
// (every piece of every goal on every model, active or not: the count is
// the same at every point, the active set is not).
struct Pieces {
  std::vector<double> soft, hard;
  std::vector<char> soft_active, hard_active;
  std::vector<Eigen::VectorXd> soft_gradient, hard_gradient;
  bool finite = true;
  static double largest(const std::vector<double>& v, const std::vector<char>& active) {
    double w = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (active[i]) w = std::max(w, v[i]);
    }
    return w;
  }
  double worst_soft() const { return largest(soft, soft_active); }
  double worst_hard() const { return largest(hard, hard_active); }
  double sum_soft() const {
    double s = 0.0;
    for (std::size_t i = 0; i < soft.size(); ++i) {
      if (soft_active[i]) s += soft[i];
    }
    return s;
  }
  std::size_t active_soft() const {
    std::size_t n = 0;
    for (const char a : soft_active) n += a ? 1 : 0;
    return n;
  }
};

class Evaluation {
 public:
  Evaluation(const std::vector<const Goal*>& goals, GoalEvaluator& evaluator,
             const VariableScaling& scaling)
      : goals_(goals), evaluator_(evaluator), scaling_(scaling) {}

  Pieces at(const double* y, bool gradient) {
    const int n = scaling_.size();
    Eigen::VectorXd x(n);
    scaling_.to_physical(y, x);
    evaluator_.evaluate(x, gradient, values_);
    ++evaluations;
    Pieces p;
    for (std::size_t g = 0; g < goals_.size(); ++g) {
      for (const GoalValue& v : values_[g]) {
        for (const GoalPiece& piece : v.pieces) {
          const bool hard = goals_[g]->hard();
          if (piece.active && !std::isfinite(piece.value)) p.finite = false;
          (hard ? p.hard : p.soft).push_back(piece.active ? piece.value : 0.0);
          (hard ? p.hard_active : p.soft_active).push_back(piece.active ? 1 : 0);
          if (gradient) {
            Eigen::VectorXd dy = Eigen::VectorXd::Zero(n);
            if (piece.active && piece.gradient.size() == n) {
              for (int i = 0; i < n; ++i) dy[i] = piece.gradient[i] * scaling_.derivative(i, y[i]);
              if (!dy.allFinite()) p.finite = false;
            }
            (hard ? p.hard_gradient : p.soft_gradient).push_back(std::move(dy));
          }
        }
      }
    }
    return p;
  }

  int evaluations = 0;

 private:
  const std::vector<const Goal*>& goals_;
  GoalEvaluator& evaluator_;
  const VariableScaling& scaling_;
  std::vector<std::vector<GoalValue>> values_;
};

}  // namespace

SoftRefinementResult refine_soft_goals(const Architecture& architecture,
                                       const std::vector<const Goal*>& goals,
                                       const Eigen::VectorXd& tunable_values,
                                       const TuneOptions& tune, const SoftRefinementOptions& options,
                                       const GoalContextOptions& context) {
  if (!(options.soft_tolerance >= 0.0) || options.max_evaluations < 2) {
    throw InputError(fmt::format(
        "soft refinement: soft_tolerance = {} (>= 0), max_evaluations = {} (>= 2)",
        options.soft_tolerance, options.max_evaluations));
  }
  const std::vector<int> tunables = architecture.tunable_parameters();
  const int n = static_cast<int>(tunables.size());
  Eigen::VectorXd lower(n), upper(n);
  for (int i = 0; i < n; ++i) {
    lower[i] = architecture.parameter(tunables[i]).lower;
    upper[i] = architecture.parameter(tunables[i]).upper;
  }
  const VariableScaling scaling(tunable_values, lower, upper, tune.scaling, tune.log_floor_fraction);
  std::unique_ptr<GoalEvaluator> evaluator = make_goal_evaluator(architecture, goals, context);
  Evaluation eval(goals, *evaluator, scaling);

  std::vector<double> y0(n);
  scaling.to_scaled(tunable_values, y0.data());
  for (int i = 0; i < n; ++i) {
    y0[i] = std::clamp(y0[i], scaling.scale(i).y_lower, scaling.scale(i).y_upper);
  }
  SoftRefinementResult result;
  result.tunable_values = tunable_values;
  const Pieces start = eval.at(y0.data(), false);
  result.worst_before = result.worst_after = start.worst_soft();
  result.sum_before = result.sum_after = start.sum_soft();
  result.hard_after = start.worst_hard();
  if (start.active_soft() < 2 || !start.finite) {
    result.evaluations = eval.evaluations;
    return result;  // nothing but the worst to lower
  }
  const double cap = result.worst_before * (1.0 + options.soft_tolerance);
  const double hard_cap = 1.0 - tune.feasibility_tolerance;
  const std::size_t ns = start.soft.size(), nh = start.hard.size();

  // One evaluation per point shared by the objective and the constraints.
  std::vector<double> last_y;
  Pieces last;
  std::vector<double> best_y = y0;
  double best_sum = result.sum_before;
  const auto evaluate_at = [&](const double* y, bool gradient) -> const Pieces& {
    const std::vector<double> here(y, y + n);
    if (here != last_y || (gradient && last.soft_gradient.empty())) {
      if (eval.evaluations >= options.max_evaluations) {
        throw nlopt::forced_stop();
      }
      last = eval.at(y, true);
      last_y = here;
      if (last.soft.size() != ns || last.hard.size() != nh) last.finite = false;
      // Admissible: the worst held, every hard goal met (as the tuner counts
      // it; the solver is given the stricter hard_cap).
      if (last.finite && last.worst_soft() <= cap &&
          (nh == 0 || last.worst_hard() <= 1.0 + tune.feasibility_tolerance) &&
          last.sum_soft() < best_sum) {
        best_sum = last.sum_soft();
        best_y = here;
      }
    }
    return last;
  };
  struct Data {
    decltype(evaluate_at)* at;
    std::size_t ns, nh;
    double cap, hard_cap;
    int n;
  } data{&evaluate_at, ns, nh, cap, hard_cap, n};

  nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(n));
  std::vector<double> lo(n), hi(n);
  for (int i = 0; i < n; ++i) {
    lo[i] = std::isfinite(scaling.scale(i).y_lower) ? scaling.scale(i).y_lower : -HUGE_VAL;
    hi[i] = std::isfinite(scaling.scale(i).y_upper) ? scaling.scale(i).y_upper : HUGE_VAL;
  }
  opt.set_lower_bounds(lo);
  opt.set_upper_bounds(hi);
  opt.set_ftol_rel(options.function_tolerance);
  opt.set_xtol_abs(std::vector<double>(n, options.parameter_tolerance));
  opt.set_maxeval(options.max_evaluations);
  opt.set_min_objective(
      [](unsigned, const double* y, double* grad, void* raw) {
        const Data& d = *static_cast<Data*>(raw);
        const Pieces& p = (*d.at)(y, grad != nullptr);
        if (!p.finite) {
          if (grad) std::fill(grad, grad + d.n, 0.0);
          return HUGE_VAL;
        }
        if (grad) {
          for (int i = 0; i < d.n; ++i) grad[i] = 0.0;
          for (std::size_t k = 0; k < p.soft_gradient.size(); ++k) {
            if (!p.soft_active[k]) continue;
            for (int i = 0; i < d.n; ++i) grad[i] += p.soft_gradient[k][i];
          }
        }
        return p.sum_soft();
      },
      &data);
  // c = [soft - cap; hard - hard_cap] <= 0.
  opt.add_inequality_mconstraint(
      [](unsigned m, double* c, unsigned, const double* y, double* grad, void* raw) {
        const Data& d = *static_cast<Data*>(raw);
        const Pieces& p = (*d.at)(y, grad != nullptr);
        if (!p.finite) {
          for (unsigned r = 0; r < m; ++r) c[r] = HUGE_VAL;
          if (grad) std::fill(grad, grad + static_cast<std::size_t>(m) * d.n, 0.0);
          return;
        }
        for (unsigned r = 0; r < m; ++r) {
          const bool soft = r < d.ns;
          const bool active = soft ? p.soft_active[r] : p.hard_active[r - d.ns];
          const double v = soft ? p.soft[r] : p.hard[r - d.ns];
          if (!active) {
            c[r] = -1.0;  // padding: satisfied, no gradient
            if (grad) {
              for (int i = 0; i < d.n; ++i) grad[r * d.n + i] = 0.0;
            }
            continue;
          }
          c[r] = std::isfinite(v) ? v - (soft ? d.cap : d.hard_cap) : HUGE_VAL;
          if (grad) {
            const Eigen::VectorXd& g = soft ? p.soft_gradient[r] : p.hard_gradient[r - d.ns];
            for (int i = 0; i < d.n; ++i) grad[r * d.n + i] = std::isfinite(g[i]) ? g[i] : 0.0;
          }
        }
      },
      &data, std::vector<double>(ns + nh, 0.0));
  std::vector<double> y = y0;
  double value = 0.0;
  try {
    opt.optimize(y, value);
  } catch (const std::exception&) {
    // Roundoff, the evaluation limit or a goal evaluation's error: the best
    // admissible point seen so far is kept (the given design when none).
  }
  result.evaluations = eval.evaluations;
  if (best_y != y0) {
    Eigen::VectorXd x(n);
    scaling.to_physical(best_y.data(), x);
    const Pieces final = eval.at(best_y.data(), false);
    result.evaluations = eval.evaluations;
    if (final.finite && final.worst_soft() <= cap &&
        (nh == 0 || final.worst_hard() <= 1.0 + tune.feasibility_tolerance) &&
        final.sum_soft() < result.sum_before) {
      result.improved = true;
      result.tunable_values = x;
      result.worst_after = final.worst_soft();
      result.sum_after = final.sum_soft();
      result.hard_after = final.worst_hard();
    }
  }
  return result;
}

}  // namespace aerotune
