// How a controller block discretises an integral or a derivative: the
// integral 1/s becomes F(z) = Ts (alpha z + 1 - alpha)/(z - 1),
//   forward Euler   alpha = 0:   Ts/(z - 1)        (PX4's rate integrator)
//   backward Euler  alpha = 1:   Ts z/(z - 1)
//   Tustin          alpha = 1/2: (Ts/2)(z + 1)/(z - 1)
// and a derivative s its inverse 1/F(z), the forms of Simulink's discrete
// PID block, so gains carry their meaning to firmware written either way.
#pragma once

#include <string>
#include <vector>

namespace aerotune {

enum class IntegrationMethod { kForwardEuler, kBackwardEuler, kTustin };

// alpha of the method above.
double integration_alpha(IntegrationMethod method);
// "forward_euler", "backward_euler", "tustin".
const char* to_string(IntegrationMethod method);
const std::vector<std::string>& integration_method_names();
// Throws InputError (internal) for a name not in integration_method_names().
IntegrationMethod integration_method(const std::string& name);

}  // namespace aerotune
