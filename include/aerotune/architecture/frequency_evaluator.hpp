// Fast closed-loop frequency responses of an architecture on a fixed grid.
// (Its design: src/architecture/frequency_evaluator.cpp.)
//
// The plant is fixed during a tune, so each model's plant response is
// computed once per grid point at construction. Per evaluation only the
// small controller blocks are re-evaluated: each signal is a row of
// coefficients over the sources [v; y] (requested inputs v, plant outputs y);
// going through the controller blocks in dependence order gives the plant
// inputs u = U_v v + U_y y, and closing the plant y = P u gives
//   u = (I - U_y P)^-1 U_v v,   then any signal m = R_mv v + R_my P u.
// The controller part is shared by all models; only the small closure
// (size = number of plant inputs) is per model. Parameter derivatives
// follow the same sweep in forward mode.
//
// Uses the architecture's current parameter values (set them on the
// Architecture). Holds scratch space: one evaluator per thread.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "aerotune/architecture/architecture.hpp"

namespace aerotune {

class ClosedLoopFrequencyResponse {
 public:
  // `inputs`: exogenous inputs or injection points; `outputs`: measured
  // signals (see Architecture). `grid_rad_s`: frequencies (rad/s), each in
  // (0, pi / Ts).
  ClosedLoopFrequencyResponse(const Architecture& architecture, std::vector<std::string> inputs,
                              std::vector<std::string> outputs, std::vector<double> grid_rad_s);
  // One model only: the architecture's model `model` is this evaluator's
  // model 0 (num_models() == 1), for the channels of one model. InputError
  // for a model index out of range.
  ClosedLoopFrequencyResponse(const Architecture& architecture, int model,
                              std::vector<std::string> inputs, std::vector<std::string> outputs,
                              std::vector<double> grid_rad_s);
  // Other channels of the same loop: the architecture and grid of
  // `plant_source`, whose plant responses on the grid (the plant is fixed
  // during a tune) are shared rather than computed again. `plant_source`
  // may be destroyed afterwards.
  ClosedLoopFrequencyResponse(const ClosedLoopFrequencyResponse& plant_source,
                              std::vector<std::string> inputs, std::vector<std::string> outputs);
  // Other channels of model `model` alone (this evaluator's model 0) on
  // another grid: the plant's reduction of `plant_source` (which evaluates
  // that model) taken over, its responses on `grid_rad_s` computed by it;
  // the same numbers as the one-model constructor. InputError for a model
  // the source does not evaluate.
  ClosedLoopFrequencyResponse(const ClosedLoopFrequencyResponse& plant_source, int model,
                              std::vector<std::string> inputs, std::vector<std::string> outputs,
                              std::vector<double> grid_rad_s);
  ~ClosedLoopFrequencyResponse();
  ClosedLoopFrequencyResponse(ClosedLoopFrequencyResponse&&) noexcept;

  const std::vector<double>& grid() const;
  int num_models() const;
  int num_inputs() const { return static_cast<int>(inputs_.size()); }
  int num_outputs() const { return static_cast<int>(outputs_.size()); }

  // Transfer (outputs x inputs) of every model at grid point k: out[m].
  void evaluate(int k, std::vector<Eigen::MatrixXcd>& out);
  // At an arbitrary frequency (the plant is evaluated there; for refining peaks).
  void evaluate_at(double w_rad_s, std::vector<Eigen::MatrixXcd>& out);
  // Only some entries of every model's transfer at grid point k, cheaper
  // than evaluate() when few are needed: out(e, m) = entry (entries[e].first
  // = output index, .second = input index) of model m. Same values as
  // evaluate() to rounding. No allocation once `out` has its size.
  void evaluate_entries(int k, const std::vector<std::pair<int, int>>& entries,
                        Eigen::MatrixXcd& out);
  // The same at every grid point, for less (the controller program runs
  // once for several points at a time): out(k, e + m * entries.size()) is
  // evaluate_entries(k, entries, .)(e, m), bit for bit; each entry of each
  // model one column over the grid.
  void evaluate_entries_on_grid(const std::vector<std::pair<int, int>>& entries,
                                Eigen::MatrixXcd& out);

  // Value and derivatives with respect to architecture parameters `params`:
  // dout[m][j] = d out[m] / d params[j]. `k` a grid index, or use the _at form.
  void evaluate_with_derivatives(int k, const std::vector<int>& params,
                                 std::vector<Eigen::MatrixXcd>& out,
                                 std::vector<std::vector<Eigen::MatrixXcd>>& dout);
  void evaluate_with_derivatives_at(double w_rad_s, const std::vector<int>& params,
                                    std::vector<Eigen::MatrixXcd>& out,
                                    std::vector<std::vector<Eigen::MatrixXcd>>& dout);

 private:
  struct Impl;
  ClosedLoopFrequencyResponse(const Architecture& architecture, std::vector<std::string> inputs,
                              std::vector<std::string> outputs, std::vector<double> grid_rad_s,
                              const Impl* plant_source, int only_model, bool same_grid);
  std::vector<std::string> inputs_, outputs_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aerotune
