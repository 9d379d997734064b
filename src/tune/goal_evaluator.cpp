// The default GoalEvaluator: one Architecture copy and one GoalContext per
// evaluator (the context refers to the copy), so evaluators never share
// mutable state and each start's evaluations depend on nothing but its own
// history.
#include <cstring>
#include <memory>

#include "aerotune/goals/goal_context.hpp"
#include "aerotune/tune/tune.hpp"

namespace aerotune {

namespace {

class ContextEvaluator final : public GoalEvaluator {
 public:
  ContextEvaluator(const Architecture& architecture, const std::vector<const Goal*>& goals,
                   const GoalContextOptions& options)
      : architecture_(architecture),
        context_(architecture_, options),
        goals_(goals),
        tunables_(architecture_.tunable_parameters()) {}

  void evaluate(const Eigen::VectorXd& tunable_values, bool gradient,
                std::vector<std::vector<GoalValue>>& out) override {
    set(tunable_values);
    out.resize(goals_.size());
    for (std::size_t g = 0; g < goals_.size(); ++g) goals_[g]->evaluate(context_, gradient, out[g]);
  }

  void evaluate_subset(const Eigen::VectorXd& tunable_values, bool gradient,
                       const std::vector<int>& goals,
                       std::vector<std::vector<GoalValue>>& out) override {
    set(tunable_values);
    out.resize(goals.size());
    for (std::size_t i = 0; i < goals.size(); ++i) {
      goals_.at(static_cast<std::size_t>(goals[i]))->evaluate(context_, gradient, out[i]);
    }
  }

 private:
  void set(const Eigen::VectorXd& tunable_values) {
    // The same point again (SLSQP asks for the gradient at a point its line
    // search has just evaluated without one): the context's caches still
    // hold its closed loops, grid sweep, peaks and simulations, so only the
    // derivatives are computed. Same values, bit for bit.
    if (has_last_ && last_.size() == tunable_values.size() &&
        std::memcmp(last_.data(), tunable_values.data(),
                    sizeof(double) * static_cast<std::size_t>(last_.size())) == 0) {
      return;
    }
    has_last_ = false;  // until every parameter is set (set_parameters may throw)
    architecture_.set_parameters(tunables_, tunable_values);
    context_.prepare();
    last_ = tunable_values;
    has_last_ = true;
  }

  Architecture architecture_;  // declared before context_, which refers to it
  GoalContext context_;
  std::vector<const Goal*> goals_;
  std::vector<int> tunables_;
  Eigen::VectorXd last_;  // the point the context was last prepared for
  bool has_last_ = false;
};

}  // namespace

void GoalEvaluator::evaluate_subset(const Eigen::VectorXd& tunable_values, bool gradient,
                                    const std::vector<int>& goals,
                                    std::vector<std::vector<GoalValue>>& out) {
  std::vector<std::vector<GoalValue>> all;
  evaluate(tunable_values, gradient, all);
  out.resize(goals.size());
  for (std::size_t i = 0; i < goals.size(); ++i) {
    out[i] = std::move(all.at(static_cast<std::size_t>(goals[i])));
  }
}

std::unique_ptr<GoalEvaluator> make_goal_evaluator(const Architecture& architecture,
                                                   const std::vector<const Goal*>& goals,
                                                   const GoalContextOptions& context) {
  return std::make_unique<ContextEvaluator>(architecture, goals, context);
}

TuneResult tune(const Architecture& architecture, const std::vector<const Goal*>& goals,
                const TuneOptions& options, const GoalContextOptions& context) {
  // The factory runs once per start (serialised), on a copy of the caller's
  // architecture at its start values.
  const GoalEvaluatorFactory factory = [&architecture, &goals, &context]() {
    return make_goal_evaluator(architecture, goals, context);
  };
  return tune(architecture, goals, factory, options);
}

TuneResult tune(const Architecture& architecture, const std::vector<std::unique_ptr<Goal>>& goals,
                const TuneOptions& options, const GoalContextOptions& context) {
  std::vector<const Goal*> pointers;
  pointers.reserve(goals.size());
  for (const auto& goal : goals) pointers.push_back(goal.get());
  return tune(architecture, pointers, options, context);
}

}  // namespace aerotune
