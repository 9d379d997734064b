// A fit model simulated over a record (record_simulation.hpp) with the
// exact derivatives of the sampled outputs per parameter, per input bias:
// the sensitivity s = dx/dp obeys s' = A s + A' x + B' u, so the pair
// [x; s] is one linear system of twice the order, driven by the same
// linearly interpolated inputs and integrated by the same exact formula:
// its samples are the exact derivatives of the simulation's.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "aerotune/ident/fit_model.hpp"
#include "aerotune/ident/record_simulation.hpp"

namespace aerotune {

struct RecordResponse {
  Eigen::MatrixXd y;                // samples x outputs
  std::vector<Eigen::MatrixXd> dy;  // per differentiated parameter
  std::vector<Eigen::MatrixXd> dy_dbias;  // per model input
};

class RecordSimulator {
 public:
  // `outputs`: model output indices simulated; `parameters`: indices to
  // differentiate by (none of them an input delay).
  RecordSimulator(const FitModel& model, std::vector<int> outputs, std::vector<int> parameters);

  void simulate(const Eigen::VectorXd& values, const TimeRecord& record, const RecordOffsets& offsets,
                bool derivatives, RecordResponse& out) const;

 private:
  const FitModel& model_;
  std::vector<int> outputs_;
  std::vector<int> parameters_;
};

// Exact first-order-hold discretisation (record_simulation.hpp) of (A, B) at T.
struct FirstOrderHold {
  Eigen::MatrixXd phi, g1, g2_over_t;
};
FirstOrderHold first_order_hold(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double t);

// The record's inputs delayed by `delays` (s, per input) and biased.
Eigen::MatrixXd delayed_inputs(const Eigen::MatrixXd& inputs, double sample_time, const std::vector<double>& delays,
                               const Eigen::VectorXd& bias);

}  // namespace aerotune
