// The `cascaded-inner-loop` template: from a short axis table, the full
// diagram of the reference architecture (docs/reference/tuning-problem.md).
//
// Per attitude axis (roll, pitch, yaw), signals prefixed "<axis>.":
//   cmd --cf--> ref, rate_ref_cf;   rate_ref = rate_ref_cf + w_tc
//   e_angle = ref - <angle>;        e_rate = rate_ref - <rate>
//   u_fb = pid(e_angle, e_rate, aw);  u_ff = ff(rate_ref)
//   u_c = u_fb + u_ff --notch--> u_notch --sign--> u_cmd --sat--> <actuator>
//   aw = sign * (sat excess)       (back-calculation anti-windup)
// Heave (no angle): cmd --cf--> ref (climb-rate reference);
//   e = ref - <rate>;  u_fb = pi(e, aw);  u_ff = ff(ref); no notch.
// Exogenous inputs: <axis>.cmd, and <axis>.w_tc on attitude axes.
// Parameters "<axis>.<name>": cf wn, zeta; pid kP kI kD kaw (pi kP kI kaw);
// ff a b c; notch wz zz wp zp. Tunable by default: kP kI kD a b c.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "aerotune/architecture/diagram.hpp"
#include "aerotune/blocks/factory.hpp"

namespace aerotune {

struct NotchSettings {
  double wz_rad_s = 0.0;  // zero-pair natural frequency (rad/s)
  double zz = 0.0;        // zero-pair damping
  double wp_rad_s = 30.0; // pole (pair) frequency (rad/s); double real pole when zp = 1
  double zp = 1.0;        // pole-pair damping
};

struct CascadedAxis {
  std::string name;      // "roll"
  std::string actuator;  // plant input driven by this axis, e.g. "dlat"
  double sign = 1.0;     // plant input = sign * controller output (+1 or -1)
  std::string angle;     // controlled angle output, e.g. "phi"; empty for a rate-only axis (heave)
  std::string rate;      // rate output, e.g. "p" (heave: "hdot")
  double wn_hz = 1.0;    // command-filter natural frequency (Hz)
  double zeta = 1.0;     // command-filter damping
  std::optional<NotchSettings> notch;
  bool turn_coordination = true;  // attitude axes: add the <axis>.w_tc input to the rate reference
  // Overrides of the axis's parameters by local name (kP, a, wn, ...): start
  // values, tunable flags, bounds.
  std::vector<ParameterOverride> parameters;
  std::string location;  // "file:line: key.path" for messages
};

struct CascadedInnerLoopSpec {
  double sample_time = 0.01;      // controller sample time (s)
  double actuator_lower = -1.0;   // actuator range, plant-input units
  double actuator_upper = 1.0;
  double antiwindup_gain = 10.0;  // back-calculation gain kaw (1/s)
  std::vector<CascadedAxis> axes;
};

// Throws InputError naming the axis for a bad table (sign not +-1, repeated
// axis or actuator, missing rate output, ...).
Diagram expand_cascaded_inner_loop(const CascadedInnerLoopSpec& spec);

}  // namespace aerotune
