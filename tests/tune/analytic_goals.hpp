// Test problems for the optimiser with known optima: goals whose pieces are
// closed-form functions of the tunable parameters, and an architecture that
// is only a container for those parameters (a chain of gain blocks).
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/blocks/factory.hpp"
#include "aerotune/core/error.hpp"
#include "aerotune/goals/goal.hpp"
#include "aerotune/tune/tune.hpp"

namespace aerotune::testing {

struct ParameterSetting {
  double value;
  double lower;
  double upper;
};

// r -> k0 -> k1 -> ... -> u -> plant -> y, with parameter "g<i>.k" tunable
// in [lower, upper]; `models` copies of a first-order plant.
inline Architecture parameter_architecture(const std::vector<ParameterSetting>& parameters,
                                           int models = 1) {
  constexpr double kTs = 0.01;
  Diagram d;
  d.sample_time = kTs;
  d.inputs = {"r"};
  d.plant_inputs = {"u"};
  d.plant_outputs = {"y"};
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    BlockSpec spec;
    spec.type = "gain";
    spec.name = "g" + std::to_string(i);
    spec.sample_time = kTs;
    ParameterOverride o;
    o.name = "k";
    o.value = parameters[i].value;
    o.tunable = true;
    o.lower = parameters[i].lower;
    o.upper = parameters[i].upper;
    spec.parameters = {o};
    const std::string in = i == 0 ? "r" : "s" + std::to_string(i - 1);
    const std::string out = i + 1 == parameters.size() ? "u" : "s" + std::to_string(i);
    d.blocks.push_back({make_block(spec), {in}, {out}, ""});
  }
  std::vector<std::unique_ptr<Block>> plants;
  std::vector<std::string> names;
  for (int m = 0; m < models; ++m) {
    BlockSpec spec;
    spec.type = "plant";
    spec.name = "plant";
    spec.sample_time = kTs;
    spec.model = StateSpace(Eigen::MatrixXd::Constant(1, 1, -1.0), Eigen::MatrixXd::Constant(1, 1, 1.0),
                            Eigen::MatrixXd::Constant(1, 1, 1.0), Eigen::MatrixXd::Zero(1, 1), 0.0,
                            {{"x", ""}}, {{"u", ""}}, {{"y", ""}});
    plants.push_back(make_block(spec));
    names.push_back("m" + std::to_string(m));
  }
  return Architecture(std::move(d), std::move(plants), names);
}

// One smooth piece: value and gradient (physical units) at x.
struct Piece {
  std::function<double(const Eigen::VectorXd&)> value;
  std::function<Eigen::VectorXd(const Eigen::VectorXd&)> gradient;
  bool active = true;  // false: padding (value 0, zero gradient)
};

// A goal made of closed-form pieces: pieces[slot] for models()[slot].
class AnalyticGoal : public Goal {
 public:
  AnalyticGoal(std::string name, bool hard, std::vector<int> models,
               std::vector<std::vector<Piece>> pieces)
      : Goal(std::move(name), hard, std::move(models)), pieces_(std::move(pieces)) {}

  std::string kind() const override { return "analytic"; }
  bool stabilising() const override { return stabilising_; }
  // Marks the goal stabilising (see Goal::stabilising()).
  void set_stabilising(bool s) { stabilising_ = s; }
  int pieces_per_model() const override { return static_cast<int>(pieces_.front().size()); }

  void evaluate(GoalContext& /*context*/, bool /*gradient*/,
                std::vector<GoalValue>& /*out*/) const override {
    throw Error(ErrorKind::kInternal, "AnalyticGoal is evaluated through AnalyticEvaluator");
  }

  void evaluate_at(const Eigen::VectorXd& x, bool gradient, std::vector<GoalValue>& out) const {
    out.resize(models().size());
    for (std::size_t s = 0; s < models().size(); ++s) {
      GoalValue& v = out[s];
      v.model = models()[s];
      v.pieces.resize(pieces_[s].size());
      v.value = -1e300;
      for (std::size_t p = 0; p < pieces_[s].size(); ++p) {
        const Piece& piece = pieces_[s][p];
        GoalPiece& out_piece = v.pieces[p];
        out_piece.active = piece.active;
        out_piece.value = piece.active ? piece.value(x) : 0.0;
        if (gradient) {
          out_piece.gradient =
              piece.active ? piece.gradient(x) : Eigen::VectorXd::Zero(x.size()).eval();
        }
        if (piece.active) v.value = std::max(v.value, out_piece.value);
      }
      v.where = "analytic";
    }
  }

 private:
  std::vector<std::vector<Piece>> pieces_;
  bool stabilising_ = false;
};

// Evaluates AnalyticGoals directly; `hook` (if set) runs before each
// evaluation with this evaluator's evaluation count (e.g. to throw).
class AnalyticEvaluator : public GoalEvaluator {
 public:
  explicit AnalyticEvaluator(std::vector<const AnalyticGoal*> goals,
                             std::function<void(int, const Eigen::VectorXd&)> hook = {})
      : goals_(std::move(goals)), hook_(std::move(hook)) {}

  void evaluate(const Eigen::VectorXd& x, bool gradient,
                std::vector<std::vector<GoalValue>>& out) override {
    if (hook_) hook_(count_, x);
    ++count_;
    out.resize(goals_.size());
    for (std::size_t g = 0; g < goals_.size(); ++g) goals_[g]->evaluate_at(x, gradient, out[g]);
  }

 private:
  std::vector<const AnalyticGoal*> goals_;
  std::function<void(int, const Eigen::VectorXd&)> hook_;
  int count_ = 0;
};

// A test problem: goals, and the factory and pointer list tune() takes.
struct AnalyticProblem {
  std::vector<std::unique_ptr<AnalyticGoal>> goals;
  std::function<void(int, const Eigen::VectorXd&)> hook;

  AnalyticGoal& add(std::string name, bool hard, std::vector<int> models,
                    std::vector<std::vector<Piece>> pieces) {
    goals.push_back(std::make_unique<AnalyticGoal>(std::move(name), hard, std::move(models),
                                                   std::move(pieces)));
    return *goals.back();
  }
  std::vector<const Goal*> goal_pointers() const {
    std::vector<const Goal*> out;
    for (const auto& g : goals) out.push_back(g.get());
    return out;
  }
  GoalEvaluatorFactory factory() const {
    std::vector<const AnalyticGoal*> list;
    for (const auto& g : goals) list.push_back(g.get());
    auto hook_copy = hook;
    return [list, hook_copy]() { return std::make_unique<AnalyticEvaluator>(list, hook_copy); };
  }
};

// Piece helpers.
inline Piece quadratic(double cx, double cy, double scale, double offset = 0.0) {
  // scale * ((x0 - cx)^2 + (x1 - cy)^2) + offset
  return {[=](const Eigen::VectorXd& x) {
            return scale * ((x[0] - cx) * (x[0] - cx) + (x[1] - cy) * (x[1] - cy)) + offset;
          },
          [=](const Eigen::VectorXd& x) {
            Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
            g[0] = 2.0 * scale * (x[0] - cx);
            g[1] = 2.0 * scale * (x[1] - cy);
            return g;
          }};
}

inline Piece linear(double a0, double a1, double c) {
  // a0 x0 + a1 x1 + c
  return {[=](const Eigen::VectorXd& x) { return a0 * x[0] + a1 * x[1] + c; },
          [=](const Eigen::VectorXd& x) {
            Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
            g[0] = a0;
            g[1] = a1;
            return g;
          }};
}

// `piece`, but not finite where x0 > limit: like an unstable loop's
// overflowing step response.
inline Piece not_finite_beyond(Piece piece, double limit) {
  const auto value = piece.value;
  piece.value = [=](const Eigen::VectorXd& x) {
    return x[0] > limit ? std::numeric_limits<double>::infinity() : value(x);
  };
  return piece;
}

inline Piece padding() {
  Piece p;
  p.active = false;
  return p;
}

}  // namespace aerotune::testing
