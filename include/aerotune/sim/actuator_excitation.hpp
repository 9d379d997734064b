// The architecture an identification flight flies: an exogenous input added
// to an actuator's command, as a flight computer adds its excitation
// (delta_SID) to the control law's output. The sum goes through the
// actuator's saturation when a saturation block drives the actuator, so
// the range and the anti-windup act on what is flown; otherwise it is added
// to the actuator signal itself. The architecture given is not changed: the
// tuned design stays as it was; this one is for simulation.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "aerotune/architecture/architecture.hpp"

namespace aerotune {

// One (actuator, input name) per injection, e.g. {"dlat", "dlat_sid"}: a new
// exogenous input `name` (appended to diagram.inputs, in this order) added to
// the command of plant input `actuator`. Parameter values are kept. Throws
// InputError for an actuator that is not a plant input (did-you-mean) or a
// name that is already a signal.
Architecture with_actuator_excitations(
    const Architecture& architecture,
    const std::vector<std::pair<std::string, std::string>>& injections);

}  // namespace aerotune
