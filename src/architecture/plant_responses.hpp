// The plant's frequency responses for the closed-loop frequency evaluator.
// The plant is fixed during a tune: each model's response between the
// diagram's plant channels is computed once per grid point and shared by
// every evaluator of the same loop and grid; off the grid, the responses of
// the last few frequencies are kept (the derivatives at a refined peak
// follow the value there).
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <vector>

#include "aerotune/architecture/architecture.hpp"
#include "aerotune/lti/frequency_response.hpp"

namespace aerotune::frequency_detail {

class PlantResponses {
 public:
  // Models `models` (architecture model indices) of `architecture`, on the grid.
  PlantResponses(const Architecture& architecture, const std::vector<int>& models,
                 const std::vector<double>& grid_rad_s);
  // Another evaluator's: the grid responses shared, the off-grid memo its own.
  PlantResponses(const PlantResponses& other);
  // Model `model` (index into other's models) of another's, on another
  // grid: its reduction taken over, the grid responses computed by it.
  PlantResponses(const PlantResponses& other, int model, const std::vector<double>& grid_rad_s);

  int num_models() const { return static_cast<int>(evaluators_.size()); }
  // Model m's response (plant outputs x plant inputs) at grid point k.
  const Eigen::MatrixXcd& on_grid(int m, std::size_t k) const { return (*grid_)[m][k]; }
  // Every model's response at w (rad/s), from the memo or computed there.
  const std::vector<Eigen::MatrixXcd>& at(double w_rad_s);

 private:
  // (*grid_)[m][k]: immutable once made, hence shared.
  std::shared_ptr<const std::vector<std::vector<Eigen::MatrixXcd>>> grid_;
  // Per model: the plant restricted to the diagram's plant channels, so that
  // an off-grid point solves only for the inputs the loop uses.
  std::vector<FrequencyResponseEvaluator> evaluators_;
  struct Memo {
    double w = -1.0;
    std::vector<Eigen::MatrixXcd> p;
  };
  static constexpr int kMemo = 16;
  std::vector<Memo> memo_;
  int memo_next_ = 0;
};

}  // namespace aerotune::frequency_detail
