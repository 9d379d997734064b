// Unit-step simulations of each model's union closed loop and the adjoint
// (backward) passes that give the gradients of their functionals.
//
// A step simulates only the states its input reaches that a requested
// output depends on (a state the input does not reach stays exactly zero;
// one no requested output depends on does not matter to them), from A's
// pattern at the current parameters. An adjoint runs only on the states
// that reach its outputs and that the gradient reads. Gradients of
// J = sum_k w(k) y(k) are one backward pass, then <dA, sum_k lambda_{k+1}
// x_k^T> per parameter, on the sub-block of dA's nonzero entries.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "aerotune/goals/goal_context.hpp"
#include "goals/closed_loop_realization.hpp"
#include "goals/time_requests.hpp"

namespace aerotune::goals_detail {

class StepResponses {
 public:
  StepResponses(int num_models, int num_tunables, ClosedLoopRealizations& loops,
                const TimeRequests& requests, const long long& version, GoalContextStats& stats);
  ~StepResponses();

  // Forgets every simulation (the union changed).
  void reset(int num_union_inputs);
  const StepSimulation& step(int model, int input);
  void functional_gradient(int model, int input, const std::vector<OutputWeights>& terms,
                           Eigen::Ref<Eigen::VectorXd> gradient);
  void sample_gradients(int model, int input, int row, const std::vector<int>& samples,
                        Eigen::MatrixXd& gradients);
  // C (I - A)^-1 B + D for union output `row` and union input `input`;
  // false when the loop is not `stable` or I - A is singular.
  bool final_value(int model, int input, int row, bool stable, double& value,
                   Eigen::VectorXd* gradient);

 private:
  struct Reach;
  struct PerModel;
  void ensure_reach(int model, int input);
  void select_simulated(PerModel& c, const StateSpace& sys, const StateGraph& graph, int input);
  bool cover_gradient(PerModel& c, const ClosedLoopModel& loop, const DerivativeIndex& index,
                      const StateGraph& graph, int input, const std::vector<int>& rows);
  void observe(PerModel& c, const StateSpace& sys, const StateGraph& graph,
               const std::vector<int>& rows);
  void restrict_adjoint(PerModel& c, const ClosedLoopModel& loop, const DerivativeIndex& index,
                        const StateGraph& graph, int input, const std::vector<int>& x_states);
  void select_adjoint_block(PerModel& c, const DerivativeIndex& index,
                            const std::vector<int>& x_states);

  int num_tunables_;
  ClosedLoopRealizations& loops_;
  const TimeRequests& requests_;
  const long long& version_;
  GoalContextStats& stats_;
  std::vector<PerModel> models_;
  // Adjoint scratch.
  Eigen::MatrixXd lambda_;
  Eigen::VectorXd vec_a_, vec_b_;
};

}  // namespace aerotune::goals_detail
