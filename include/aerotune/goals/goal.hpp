// A tuning goal: maps the architecture's tunable parameters to a normalised
// value per model (<= 1 means met) and its gradient. Goals know nothing of
// the optimiser.
//
// Smoothness: a goal's value is a maximum (over frequency, over loops, over
// time-domain channels ...). A max is not smooth, so each goal also reports
// its value as a fixed number of smooth *pieces* per model, e.g. the
// refined value at each of its K largest local frequency peaks for each
// analysis point; value = max over pieces. The optimiser imposes every
// piece as its own smooth constraint (or epigraph term). The piece count is
// fixed for the life of the goal (pad with inactive pieces, value -inf is
// not allowed: use a value well below 1, e.g. 0, with a zero gradient, and
// flag it inactive).
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "aerotune/architecture/architecture.hpp"

namespace aerotune {

class GoalContext;  // goals/goal_context.hpp: cached evaluators shared by the goals

struct GoalPiece {
  double value = 0.0;
  Eigen::VectorXd gradient;  // d value / d tunable parameters (Architecture::tunable_parameters() order)
  bool active = true;        // false: padding, value and gradient carry no information
};

struct GoalValue {
  int model = 0;  // architecture model index
  double value = std::numeric_limits<double>::quiet_NaN();  // normalised, max over pieces
  std::vector<GoalPiece> pieces;                            // pieces_per_model() entries
  // Where the value is attained, for reports: e.g. "dlat at 1.92 Hz".
  std::string where;
  double frequency_hz = std::numeric_limits<double>::quiet_NaN();  // NaN for time-domain goals
};

class Goal {
 public:
  virtual ~Goal() = default;

  const std::string& name() const { return name_; }
  virtual std::string kind() const = 0;  // "margins", "sensitivity", ...
  bool hard() const { return hard_; }
  const std::vector<int>& models() const { return models_; }  // models it applies to

  // Fixed number of smooth pieces per model.
  virtual int pieces_per_model() const = 0;

  // True for a goal whose failure makes other goals meaningless, the
  // closed-loop stability goal: an unstable loop's step responses grow
  // without bound (and overflow). A tuner may meet these first at a start
  // that fails them (TuneOptions::stabilise_first).
  virtual bool stabilising() const { return false; }

  // Values (and, when `gradient`, piece gradients) on every model the goal
  // applies to, at the architecture's current parameters. `out` gets one
  // entry per models() entry, in that order. Every piece's gradient has
  // context.num_tunables() entries (zero when `gradient` is false or the
  // piece is inactive). Call context.prepare() after changing parameters.
  // Throws NumericalError when the closed loop cannot be evaluated (e.g. a
  // diverging simulation), naming the goal's quantity and the model.
  virtual void evaluate(GoalContext& context, bool gradient, std::vector<GoalValue>& out) const = 0;

 protected:
  Goal(std::string name, bool hard, std::vector<int> models)
      : name_(std::move(name)), hard_(hard), models_(std::move(models)) {}

 private:
  std::string name_;
  bool hard_;
  std::vector<int> models_;
};

}  // namespace aerotune
