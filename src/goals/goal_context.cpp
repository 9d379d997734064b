// The goal context is a facade over four caches, each with one concern:
// frequency_channels (the closed loop on the grid and off it),
// closed_loop_realization (the time-domain closed loop and its derivatives),
// step_responses (simulations and adjoints), closed_loop_poles
// (eigenvalues). They share the parameter point's version and the
// time-domain union of signals.
#include "aerotune/goals/goal_context.hpp"

#include <fmt/format.h>

#include "aerotune/core/error.hpp"
#include "goals/closed_loop_poles.hpp"
#include "goals/closed_loop_realization.hpp"
#include "goals/frequency_channels.hpp"
#include "goals/step_responses.hpp"
#include "goals/time_requests.hpp"

namespace aerotune {

namespace {

const GoalContextOptions& validated(const GoalContextOptions& o) {
  if (!(o.peak_search.frequency_rel_tol > 0.0)) {
    throw InputError(fmt::format("goal context: peak_search.frequency_rel_tol must be > 0 (got {})",
                                 o.peak_search.frequency_rel_tol));
  }
  if (o.peak_search.max_evaluations_per_peak < 1) {
    throw InputError(
        fmt::format("goal context: peak_search.max_evaluations_per_peak must be >= 1 (got {})",
                    o.peak_search.max_evaluations_per_peak));
  }
  if (o.refine_extra < 0) {
    throw InputError(
        fmt::format("goal context: refine_extra must be >= 0 (got {})", o.refine_extra));
  }
  if (!(o.refine_fraction >= 0.0 && o.refine_fraction <= 1.0)) {
    throw InputError(fmt::format("goal context: refine_fraction must be in [0, 1] (got {})",
                                 o.refine_fraction));
  }
  if (o.memo_size < 1) {
    throw InputError(fmt::format("goal context: memo_size must be >= 1 (got {})", o.memo_size));
  }
  return o;
}

}  // namespace

struct GoalContext::Impl {
  Impl(const Architecture& architecture, const GoalContextOptions& options)
      : architecture(architecture),
        options(options),
        tunables(architecture.tunable_parameters()),
        grid(frequency_grid_rad_s(options.grid, architecture.sample_time(), "goal context")),
        frequency(architecture, grid, tunables, validated(options).memo_size, version, stats),
        requests(architecture),
        loops(architecture, tunables, requests, version, stats),
        steps(architecture.num_models(), static_cast<int>(tunables.size()), loops, requests,
              version, stats),
        poles(architecture, static_cast<int>(tunables.size()), loops, version,
              options.structured_poles) {}

  // The time-domain caches on the current union; InputError for a model
  // index out of range.
  void check_time_domain(int model) {
    if (model < 0 || model >= architecture.num_models()) {
      throw InputError(fmt::format("goal context: model index {} out of range", model));
    }
    if (requests.take_change()) {
      loops.reset();
      steps.reset(static_cast<int>(requests.union_inputs().size()));
      poles.reset();
    }
  }

  const Architecture& architecture;
  GoalContextOptions options;
  std::vector<int> tunables;
  std::vector<double> grid;
  long long version = 0;
  GoalContextStats stats;
  goals_detail::FrequencyChannels frequency;
  goals_detail::TimeRequests requests;
  goals_detail::ClosedLoopRealizations loops;
  goals_detail::StepResponses steps;
  goals_detail::ClosedLoopPoles poles;
};

GoalContext::GoalContext(const Architecture& architecture, const GoalContextOptions& options)
    : impl_(std::make_unique<Impl>(architecture, options)) {}

GoalContext::~GoalContext() = default;

const Architecture& GoalContext::architecture() const { return impl_->architecture; }
const GoalContextOptions& GoalContext::options() const { return impl_->options; }
const std::vector<int>& GoalContext::tunables() const { return impl_->tunables; }
const std::vector<double>& GoalContext::grid_rad_s() const { return impl_->grid; }
void GoalContext::prepare() { ++impl_->version; }
long long GoalContext::version() const { return impl_->version; }
const GoalContextStats& GoalContext::stats() const { return impl_->stats; }

int GoalContext::frequency_channel(const std::string& input, const std::string& output) {
  return impl_->frequency.add(input, output);
}
const ClosedLoopFrequencyResponse* GoalContext::grid_response() const {
  return impl_->frequency.grid_evaluator();
}

std::pair<std::string, std::string> GoalContext::frequency_channel_signals(int channel) const {
  return impl_->frequency.signals(channel);
}

int GoalContext::num_frequency_channels() const { return impl_->frequency.size(); }
std::string GoalContext::frequency_channel_name(int channel) const {
  return impl_->frequency.name(channel);
}
const std::complex<double>* GoalContext::grid_column(int channel, int model) {
  return impl_->frequency.grid_column(channel, model);
}
std::complex<double> GoalContext::grid_value(int channel, int model, int k) {
  const std::complex<double>* column = grid_column(channel, model);
  if (k < 0 || k >= static_cast<int>(impl_->grid.size())) {
    throw InputError(fmt::format("goal context: grid index {} out of range", k));
  }
  return column[k];
}
const std::vector<double>& GoalContext::inverse_bound_on_grid(const BoundProfile& profile) {
  return impl_->frequency.inverse_bound_on_grid(profile);
}
std::complex<double> GoalContext::value_at(int channel, int model, double w_rad_s) {
  return impl_->frequency.value_at(channel, model, w_rad_s);
}
void GoalContext::derivatives_at(int channel, int model, double w_rad_s,
                                 std::complex<double>& value, Eigen::VectorXcd& gradient) {
  impl_->frequency.derivatives_at(channel, model, w_rad_s, value, gradient);
}

int GoalContext::time_request(const std::vector<std::string>& inputs,
                              const std::vector<std::string>& outputs, int steps) {
  return impl_->requests.add(inputs, outputs, steps);
}
int GoalContext::num_time_requests() const { return impl_->requests.size(); }
void GoalContext::time_request_signals(int handle, std::vector<std::string>& inputs,
                                       std::vector<std::string>& outputs) const {
  inputs.clear();
  outputs.clear();
  for (int i : impl_->requests.inputs(handle)) inputs.push_back(impl_->requests.union_inputs()[i]);
  for (int o : impl_->requests.outputs(handle)) outputs.push_back(impl_->requests.union_outputs()[o]);
}
const std::vector<int>& GoalContext::time_inputs(int handle) const {
  return impl_->requests.inputs(handle);
}
const std::vector<int>& GoalContext::time_outputs(int handle) const {
  return impl_->requests.outputs(handle);
}
int GoalContext::union_steps() const { return impl_->requests.steps(); }
int GoalContext::num_union_inputs() const {
  return static_cast<int>(impl_->requests.union_inputs().size());
}
int GoalContext::num_union_outputs() const {
  return static_cast<int>(impl_->requests.union_outputs().size());
}

const ClosedLoopModel& GoalContext::closed_loop(int model, bool derivatives) {
  impl_->check_time_domain(model);
  return impl_->loops.get(model, derivatives);
}
const StepSimulation& GoalContext::step(int model, int input) {
  impl_->check_time_domain(model);
  return impl_->steps.step(model, input);
}
const ClosedLoopEigen& GoalContext::eigen(int model) {
  impl_->check_time_domain(model);
  return impl_->poles.eigen(model);
}
bool GoalContext::eigenvalue_derivative(int model, int index, Eigen::VectorXcd& dz) {
  impl_->check_time_domain(model);
  return impl_->poles.derivative(model, index, dz);
}
void GoalContext::step_functional_gradient(int model, int input,
                                           const std::vector<OutputWeights>& terms,
                                           Eigen::Ref<Eigen::VectorXd> gradient) {
  impl_->check_time_domain(model);
  impl_->steps.functional_gradient(model, input, terms, gradient);
}
void GoalContext::step_sample_gradients(int model, int input, int row,
                                        const std::vector<int>& samples,
                                        Eigen::MatrixXd& gradients) {
  impl_->check_time_domain(model);
  impl_->steps.sample_gradients(model, input, row, samples, gradients);
}
bool GoalContext::step_final_value(int model, int input, int row, double& value,
                                   Eigen::VectorXd* gradient) {
  impl_->check_time_domain(model);
  impl_->loops.get(model, gradient != nullptr);
  const bool stable = impl_->poles.stable(model);
  return impl_->steps.final_value(model, input, row, stable, value, gradient);
}

}  // namespace aerotune
