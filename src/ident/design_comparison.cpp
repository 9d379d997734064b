#include "aerotune/ident/design_comparison.hpp"

#include <fmt/format.h>

#include <cmath>

#include "aerotune/core/error.hpp"
#include "aerotune/lti/analysis.hpp"
#include "aerotune/lti/discretize.hpp"
#include "aerotune/lti/simulate.hpp"

namespace aerotune {

DesignedStep designed_step_response(const StateSpace& closed_loop, int input, int output,
                                    double dt, int samples, const StepMetricsOptions& metrics) {
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    throw InputError(fmt::format("designed step: sample time {} must be finite and > 0", dt));
  }
  if (input < 0 || input >= closed_loop.num_inputs() || output < 0 ||
      output >= closed_loop.num_outputs()) {
    throw InputError(fmt::format("designed step: channel {} -> {} outside the loop's {} inputs "
                                 "and {} outputs", input, output, closed_loop.num_inputs(),
                                 closed_loop.num_outputs()));
  }
  if (samples < 2) throw InputError("designed step: need at least two samples");
  const StateSpace channel = closed_loop.select_indices({input}, {output});
  StateSpace discrete = channel;
  if (!channel.is_discrete()) {
    discrete = discretize(channel, dt);
  } else if (std::abs(channel.sample_time() - dt) > 1e-9 * dt) {
    throw InputError(fmt::format("designed step: the loop is discrete with sample time {} s, "
                                 "the record's is {} s", channel.sample_time(), dt));
  }
  DesignedStep out;
  out.step = step_response(discrete, 0, samples).y.col(0);
  out.dc_gain = dc_gain(discrete)(0, 0);
  const Eigen::VectorXd t =
      Eigen::VectorXd::LinSpaced(samples, 0.0, static_cast<double>(samples - 1) * dt);
  double final_value = out.dc_gain;
  if (!std::isfinite(final_value) || final_value == 0.0) {
    final_value = out.step(samples - 1);
    out.note = std::isfinite(out.dc_gain)
                   ? "the loop's DC gain is 0: figures are relative to the last sample"
                   : "the loop has a pole at z = 1: figures are relative to the last sample";
  }
  if (final_value != 0.0) {
    out.metrics = step_metrics(t, out.step, final_value, metrics);
  } else {
    out.note = "the response ends at 0: rise, overshoot and settling are undefined";
  }
  return out;
}

}  // namespace aerotune
