// The closed-loop frequency channels the goals ask for (input signal ->
// output signal, every loop closed), on the grid and off it.
//
// On the grid, every channel of every model is evaluated in one sweep of
// one ClosedLoopFrequencyResponse between the union of the channels' inputs
// and outputs, once per parameter point, at first use: the controller
// blocks dominate, so one union request costs about what a single channel
// does. Off the grid (peak refinement, gradients) a channel uses a
// single-channel evaluator restricted to its model, whose results are
// memoised for the last few frequencies.
#pragma once

#include <complex>
#include <memory>
#include <string>
#include <vector>

#include "aerotune/architecture/frequency_evaluator.hpp"
#include "aerotune/goals/bound_profile.hpp"
#include "aerotune/goals/goal_context.hpp"

namespace aerotune::goals_detail {

class FrequencyChannels {
 public:
  FrequencyChannels(const Architecture& architecture, const std::vector<double>& grid,
                    const std::vector<int>& tunables, int memo_size, const long long& version,
                    GoalContextStats& stats);
  ~FrequencyChannels();

  int add(const std::string& input, const std::string& output);
  int size() const { return static_cast<int>(channels_.size()); }
  std::string name(int channel) const;
  std::pair<std::string, std::string> signals(int channel) const;  // (input, output)
  // The union evaluator on the grid (nullptr before the first channel is
  // read there).
  const ClosedLoopFrequencyResponse* grid_evaluator() const { return grid_evaluator_.get(); }
  const std::complex<double>* grid_column(int channel, int model);
  const std::vector<double>& inverse_bound_on_grid(const BoundProfile& profile);
  std::complex<double> value_at(int channel, int model, double w_rad_s);
  void derivatives_at(int channel, int model, double w_rad_s, std::complex<double>& value,
                      Eigen::VectorXcd& gradient);

 private:
  struct Channel;
  void ensure_union();
  void ensure_grid();
  ClosedLoopFrequencyResponse& channel_evaluator(int channel, int model);

  const Architecture& architecture_;
  const std::vector<double>& grid_;
  const std::vector<int>& tunables_;
  int memo_size_;
  const long long& version_;
  GoalContextStats& stats_;
  // The union request on the grid, and the channels.
  std::vector<std::string> inputs_, outputs_;
  std::vector<std::unique_ptr<Channel>> channels_;
  std::unique_ptr<ClosedLoopFrequencyResponse> grid_evaluator_;
  bool union_changed_ = false;
  long long grid_version_ = -1;
  // The channels' entries of the union transfer, (output, input) per
  // channel; the sweep evaluates only these.
  std::vector<std::pair<int, int>> grid_entries_;
  Eigen::MatrixXcd grid_values_;  // (k, channel + model * channels)
  // Per model: its first single-channel evaluator, whose plant reduction
  // the model's later ones share (owned by its channel).
  std::vector<const ClosedLoopFrequencyResponse*> plant_sources_;
  struct GridBound {
    std::vector<BoundPoint> points;
    std::vector<double> inverse;
  };
  std::vector<GridBound> bounds_;
};

}  // namespace aerotune::goals_detail
