#include "tune/epigraph_problem.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "aerotune/core/error.hpp"

namespace aerotune::tune_detail {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// NaN ranks last.
double rank_value(double v) { return std::isnan(v) ? std::numeric_limits<double>::infinity() : v; }

}  // namespace

ProblemLayout::ProblemLayout(const std::vector<const Goal*>& goal_list, int tunables,
                             double tolerance, double t_lower_bound)
    : num_tunables(tunables), feasibility_tolerance(tolerance), t_lower(t_lower_bound) {
  if (goal_list.empty()) throw InputError("tune: nothing to tune for: no goals");
  for (const Goal* goal : goal_list) {
    if (goal == nullptr) throw InputError("tune: a goal is null");
    GoalRows rows;
    rows.goal = goal;
    rows.num_models = static_cast<int>(goal->models().size());
    rows.pieces = goal->pieces_per_model();
    if (rows.num_models == 0) {
      throw InputError(fmt::format("tune: goal '{}' applies to no model", goal->name()));
    }
    if (rows.pieces < 1) {
      throw InputError(fmt::format("tune: goal '{}' has {} pieces per model, needs at least 1",
                                   goal->name(), rows.pieces));
    }
    rows.first_row = num_rows;
    num_rows += rows.num_models * rows.pieces;
    (goal->hard() ? has_hard : has_soft) = true;
    goals.push_back(rows);
  }
}

bool better(const PointScore& a, const PointScore& b, bool has_soft) {
  if (a.feasible != b.feasible) return a.feasible;
  if (a.feasible && has_soft) return rank_value(a.soft) < rank_value(b.soft);
  return rank_value(a.hard) < rank_value(b.hard);
}

bool prefer_final_point(const PointScore& final, const PointScore* best, bool has_soft,
                        double soft_tolerance) {
  if (best == nullptr || !better(*best, final, has_soft)) return true;
  if (!final.feasible) return false;
  return !has_soft || final.soft - best->soft <= soft_tolerance * std::abs(best->soft);
}

EpigraphProblem::EpigraphProblem(const ProblemLayout& layout, const VariableScaling& scaling,
                                 GoalEvaluator& evaluator, RunLimits limits)
    : layout_(layout), scaling_(scaling), evaluator_(evaluator), limits_(limits) {
  const int n = layout_.num_tunables;
  const int m = layout_.num_rows;
  values_.resize(layout_.goals.size());
  last_y_.setZero(n);
  x_.setZero(n);
  dxdy_.setZero(n);
  piece_value_.setZero(m);
  row_uses_t_.setZero(m);
  row_active_.setZero(m);
  piece_gradient_.setZero(m, n);
  for (const GoalRows& g : layout_.goals) {
    const bool uses_t = !g.goal->hard() || !layout_.has_soft;
    row_uses_t_.segment(g.first_row, g.num_models * g.pieces).setConstant(uses_t ? 1 : 0);
  }
}

void EpigraphProblem::variable_bounds(double* lower, double* upper) const {
  const int n = layout_.num_tunables;
  for (int i = 0; i < n; ++i) {
    lower[i] = scaling_.scale(i).y_lower;
    upper[i] = scaling_.scale(i).y_upper;
  }
  lower[n] = layout_.t_lower;
  upper[n] = std::numeric_limits<double>::infinity();
}

void EpigraphProblem::request_stop(StopReason reason, const std::string& message) {
  if (stop_reason_ != StopReason::kNone) return;  // the first reason stands
  stop_reason_ = reason;
  stop_message_ = message;
}

bool EpigraphProblem::check_interrupts() {
  if (limits_.stop != nullptr && limits_.stop->load(std::memory_order_relaxed)) {
    request_stop(StopReason::kStopped, "stopped on request");
  } else if (limits_.max_time_s > 0.0) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - limits_.start_time)
            .count();
    if (elapsed > limits_.max_time_s) {
      request_stop(StopReason::kMaxTime,
                   fmt::format("{:.3g} s reached (max_time_in_seconds)", elapsed));
    }
  }
  return stop_reason_ == StopReason::kNone;
}

bool EpigraphProblem::check_limits(bool gradient) {
  if (!check_interrupts()) return false;
  if (evaluations_ >= limits_.max_evaluations) {
    request_stop(StopReason::kMaxEvaluations,
                 fmt::format("{} evaluations reached (max_evaluations)", evaluations_));
  } else if (gradient && gradient_evaluations_ >= limits_.max_gradient_evaluations) {
    request_stop(StopReason::kMaxIterations,
                 fmt::format("{} iterations reached (max_iterations)", gradient_evaluations_));
  }
  return stop_reason_ == StopReason::kNone;
}

EpigraphProblem::Status EpigraphProblem::evaluate(const double* z, bool gradient) {
  if (stop_reason_ != StopReason::kNone) return Status::kStop;
  const int n = layout_.num_tunables;
  const bool same_point =
      has_values_ && (n == 0 || std::memcmp(last_y_.data(), z, sizeof(double) * n) == 0);
  if (same_point && (!gradient || has_gradient_)) {
    // No evaluation, but stop requests and the time limit still apply (a
    // solver cycling on one point must not run forever).
    if (!check_interrupts()) return Status::kStop;
    return last_finite_ ? Status::kOk : Status::kNonFinite;
  }
  if (!check_limits(gradient)) return Status::kStop;
  return evaluate_now(z, gradient);
}

bool EpigraphProblem::final_point(const double* z, PointScore* final_score, Eigen::VectorXd* x) {
  if (exception_) return false;
  const int n = layout_.num_tunables;
  const bool same_point =
      has_values_ && (n == 0 || std::memcmp(last_y_.data(), z, sizeof(double) * n) == 0);
  if (!same_point && evaluate_now(z, false) != Status::kOk) return false;
  if (!last_finite_) return false;
  *final_score = score();
  *x = x_;
  return true;
}

EpigraphProblem::Status EpigraphProblem::evaluate_now(const double* z, bool gradient) {
  const int n = layout_.num_tunables;
  has_values_ = false;
  for (int i = 0; i < n; ++i) {
    last_y_[i] = z[i];
    x_[i] = scaling_.to_physical(i, z[i]);
    dxdy_[i] = scaling_.derivative(i, z[i]);
  }
  try {
    ++evaluations_;
    if (gradient) ++gradient_evaluations_;
    evaluator_.evaluate(x_, gradient, values_);
    // A goal breaking its own contract is an internal error, reported like
    // any other evaluation failure.
    if (values_.size() != layout_.goals.size()) {
      throw Error(ErrorKind::kInternal,
                  fmt::format("tune: the evaluator returned {} goals, expected {}",
                              values_.size(), layout_.goals.size()));
    }
    for (std::size_t g = 0; g < layout_.goals.size(); ++g) {
      const GoalRows& rows = layout_.goals[g];
      if (static_cast<int>(values_[g].size()) != rows.num_models) {
        throw Error(ErrorKind::kInternal,
                    fmt::format("tune: goal '{}' returned values for {} models, expected {}",
                                rows.goal->name(), values_[g].size(), rows.num_models));
      }
      for (int s = 0; s < rows.num_models; ++s) {
        const GoalValue& value = values_[g][s];
        if (static_cast<int>(value.pieces.size()) != rows.pieces) {
          throw Error(ErrorKind::kInternal,
                      fmt::format("tune: goal '{}' returned {} pieces on model {}, expected {}",
                                  rows.goal->name(), value.pieces.size(), value.model,
                                  rows.pieces));
        }
        if (gradient) {
          for (const GoalPiece& piece : value.pieces) {
            if (piece.active && piece.gradient.size() != n) {
              throw Error(ErrorKind::kInternal,
                          fmt::format("tune: goal '{}' returned a gradient of size {} on model "
                                      "{}, expected {} (tunable parameters)",
                                      rows.goal->name(), piece.gradient.size(), value.model, n));
            }
          }
        }
      }
    }
  } catch (const std::exception& e) {
    exception_ = std::current_exception();
    request_stop(StopReason::kEvaluationError, e.what());
    return Status::kStop;
  } catch (...) {
    exception_ = std::current_exception();
    request_stop(StopReason::kEvaluationError, "unknown exception in a goal evaluation");
    return Status::kStop;
  }

  bool finite = true;
  non_finite_.clear();
  // Every check must be finite; the first that is not names its goal, for
  // the stop message.
  const auto check = [&](bool ok, const GoalRows& rows, const GoalValue& value, const char* what) {
    if (!ok && finite) {
      non_finite_ = fmt::format("goal '{}' has a non-finite {} on model {}{}", rows.goal->name(),
                                what, value.model, value.where.empty() ? "" : " (" + value.where + ")");
    }
    finite = finite && ok;
  };
  for (std::size_t g = 0; g < layout_.goals.size(); ++g) {
    const GoalRows& rows = layout_.goals[g];
    for (int s = 0; s < rows.num_models; ++s) {
      const GoalValue& value = values_[g][s];
      check(std::isfinite(value.value), rows, value, "value");
      for (int p = 0; p < rows.pieces; ++p) {
        const int r = rows.first_row + s * rows.pieces + p;
        const GoalPiece& piece = value.pieces[p];
        row_active_[r] = piece.active ? 1 : 0;
        if (!piece.active) {
          piece_value_[r] = 0.0;
          if (gradient) piece_gradient_.row(r).setZero();
          continue;
        }
        piece_value_[r] = piece.value;
        check(std::isfinite(piece.value), rows, value, "value");
        if (gradient) {
          piece_gradient_.row(r) = piece.gradient.transpose().cwiseProduct(dxdy_.transpose());
          check(piece_gradient_.row(r).allFinite(), rows, value, "gradient");
        }
      }
    }
  }
  has_values_ = true;
  has_gradient_ = gradient;
  last_finite_ = finite;
  if (!finite) return Status::kNonFinite;

  const PointScore s = score();
  if (!has_best_ || better(s, best_score_, layout_.has_soft)) {
    has_best_ = true;
    best_score_ = s;
    best_x_ = x_;
  }
  if (gradient) check_stall(s.feasible);
  if (limits_.stop_when_feasible && s.feasible) {
    request_stop(StopReason::kFeasible, "every hard goal met");
  }
  return Status::kOk;
}

void EpigraphProblem::check_stall(bool feasible) {
  if (!layout_.has_soft || !(limits_.soft_tolerance > 0.0)) return;
  // Excursions that do not come back: once a feasible point is known, every
  // iteration, feasible or not, counts towards a longer window.
  if (has_best_ && best_score_.feasible) {
    const double best = best_score_.soft;
    if (iterations_since_progress_ < 0 ||
        progress_anchor_ - best > limits_.soft_tolerance * std::abs(best)) {
      progress_anchor_ = best;
      iterations_since_progress_ = 0;
    } else if (++iterations_since_progress_ >= kExcursionWindows * limits_.soft_tolerance_window) {
      request_stop(StopReason::kSoftTolerance,
                   fmt::format("soft value {:.6g} improved by less than {:g} (relative) over the "
                               "last {} iterations, feasible or not (soft_tolerance)",
                               best, limits_.soft_tolerance, iterations_since_progress_));
      return;
    }
  }
  // Only consecutive feasible iterations count: a solver working its way
  // back from an infeasible excursion is still making progress.
  if (!feasible) {
    best_soft_history_.clear();
    return;
  }
  best_soft_history_.push_back(best_score_.soft);
  const std::size_t window = static_cast<std::size_t>(limits_.soft_tolerance_window);
  if (best_soft_history_.size() <= window) return;
  const double now = best_soft_history_.back();
  const double before = best_soft_history_[best_soft_history_.size() - 1 - window];
  if (before - now <= limits_.soft_tolerance * std::abs(now)) {
    request_stop(StopReason::kSoftTolerance,
                 fmt::format("soft value {:.6g} improved by less than {:g} (relative) over the "
                             "last {} iterations (soft_tolerance)",
                             now, limits_.soft_tolerance, window));
  }
}

PointScore EpigraphProblem::score() const {
  PointScore s;
  double soft = -std::numeric_limits<double>::infinity();
  double hard = -std::numeric_limits<double>::infinity();
  for (std::size_t g = 0; g < layout_.goals.size(); ++g) {
    double& target = layout_.goals[g].goal->hard() ? hard : soft;
    for (const GoalValue& value : values_[g]) target = std::max(target, value.value);
  }
  s.soft = layout_.has_soft ? soft : kNaN;
  s.hard = layout_.has_hard ? hard : kNaN;
  s.feasible = !layout_.has_hard || hard <= 1.0 + layout_.feasibility_tolerance;
  return s;
}

void EpigraphProblem::constraints(const double* z, double* c) const {
  const double t = z[layout_.num_tunables];
  const double hard_target = 1.0 - layout_.feasibility_tolerance;
  for (int r = 0; r < layout_.num_rows; ++r) {
    // A hard piece aims at 1 - tolerance, so that a solver meeting its own
    // constraint tolerance still reports every hard value <= 1.
    c[r] = row_active_[r] ? piece_value_[r] - (row_uses_t_[r] ? t : hard_target) : -1.0;
  }
}

void EpigraphProblem::jacobian(double* jac) const {
  const int n = layout_.num_tunables;
  const int nv = n + 1;
  for (int r = 0; r < layout_.num_rows; ++r) {
    double* row = jac + static_cast<std::ptrdiff_t>(r) * nv;
    if (!row_active_[r]) {
      std::fill(row, row + nv, 0.0);
      continue;
    }
    for (int i = 0; i < n; ++i) row[i] = piece_gradient_(r, i);
    row[n] = row_uses_t_[r] ? -1.0 : 0.0;
  }
}

double EpigraphProblem::epigraph_start() const {
  double t = -std::numeric_limits<double>::infinity();
  for (int r = 0; r < layout_.num_rows; ++r) {
    if (row_active_[r] && row_uses_t_[r]) t = std::max(t, piece_value_[r]);
  }
  if (!std::isfinite(t)) t = 0.0;
  return std::max(t, layout_.t_lower);  // t_lower may be -inf
}

}  // namespace aerotune::tune_detail
