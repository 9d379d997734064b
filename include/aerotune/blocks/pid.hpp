// PID controller with back-calculation anti-windup, in two forms.
//
// `form: errors` (the default, the cascaded template's): angle error and
// rate error as two inputs, kD on the rate error,
//   u = kP e_angle + kI F_I(z) e_angle + kD L(z) e_rate,
// with L = 1 (no derivative filter, the default) or the first-order filter
// 1/(Tf s + 1) discretised as F_D(z)/(Tf + F_D(z)).
//
// `form: two_dof`: reference and measurement as inputs, set-point weights
// b and c on the proportional and derivative terms (systune's tunablePID2):
//   u = kP (b r - y) + kI F_I(z) (r - y) + kD D(z) (c r - y),
//   D(z) = 1/(Tf + F_D(z))   (s/(Tf s + 1); Tf = 0: the backward difference)
// `derivative_on: measurement` is c = 0 (no derivative kick on a step in r).
//
// F_I and F_D are the integration methods of integration_method.hpp (the
// integrator's default forward Euler, the derivative's backward Euler). The
// integrator state is kept in actuator units and fed the saturation excess
// aw = u_saturated - u:
//   xI[k+1] = xI[k] + Ts (kI e[k] + kaw aw[k]),   e = e_angle or r - y,
// and u carries kI Ts alpha_I e[k] besides xI (alpha_I = 0 for forward
// Euler). In linear analysis aw is zero. The filter is Tf (s) or, with
// `derivative_filter: N`, N = 1/Tf (rad/s).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "aerotune/blocks/block.hpp"
#include "aerotune/blocks/integration_method.hpp"

namespace aerotune {

struct PidOptions {
  enum class Form { kErrors, kTwoDof };
  enum class Filter { kNone, kTf, kN };
  Form form = Form::kErrors;
  Filter derivative_filter = Filter::kNone;
  bool derivative_on_measurement = false;  // two_dof: c = 0
  IntegrationMethod integrator = IntegrationMethod::kForwardEuler;
  IntegrationMethod derivative = IntegrationMethod::kBackwardEuler;

  // The option list (names, defaults, choices) of the pid type.
  static const std::vector<BlockOptionInfo>& info();
  // Throws InputError for an unknown option, value or combination.
  static PidOptions parse(const BlockOptions& options);
  OptionValues values() const;  // those that differ from the defaults
  bool has_filter_state() const {
    return derivative_filter != Filter::kNone || form == Form::kTwoDof;
  }
};

class PidBlock final : public Block {
 public:
  static constexpr const char* kType = "pid";
  // Parameters in order: kP, kI, kD (tunable, start 0, unbounded), kaw
  // (fixed, 10 1/s, i.e. a 0.1 s tracking time constant; 0 <= kaw < 2/Ts so
  // that the saturated integrator xI[k+1] = (1 - Ts kaw) xI + ... is
  // stable), then Tf (fixed 0.01 s) or N (fixed 100 rad/s) with a filter,
  // then b and c (fixed 1; two_dof, c absent on the measurement).
  static std::vector<Parameter> default_parameters(const PidOptions& options = {});
  static Channels default_inputs(const PidOptions& options = {});  // e_angle, e_rate, aw | r, y, aw
  static Channels default_outputs();                                // u

  PidBlock(std::string name, double sample_time,
           std::vector<Parameter> parameters = default_parameters(), PidOptions options = {});

  std::string type() const override { return kType; }
  std::unique_ptr<Block> clone() const override { return std::make_unique<PidBlock>(*this); }
  OptionValues option_values() const override { return options_.values(); }
  const PidOptions& options() const { return options_; }

 protected:
  StateSpace build(std::vector<RealizationDerivative>& derivatives) const override;

 private:
  PidOptions options_;
};

}  // namespace aerotune
