#include "aerotune/blocks/integration_method.hpp"

#include "aerotune/core/error.hpp"

namespace aerotune {

double integration_alpha(IntegrationMethod method) {
  switch (method) {
    case IntegrationMethod::kForwardEuler: return 0.0;
    case IntegrationMethod::kBackwardEuler: return 1.0;
    case IntegrationMethod::kTustin: return 0.5;
  }
  return 0.0;
}

const char* to_string(IntegrationMethod method) {
  switch (method) {
    case IntegrationMethod::kForwardEuler: return "forward_euler";
    case IntegrationMethod::kBackwardEuler: return "backward_euler";
    case IntegrationMethod::kTustin: return "tustin";
  }
  return "";
}

const std::vector<std::string>& integration_method_names() {
  static const std::vector<std::string> names = {"forward_euler", "backward_euler", "tustin"};
  return names;
}

IntegrationMethod integration_method(const std::string& name) {
  if (name == "forward_euler") return IntegrationMethod::kForwardEuler;
  if (name == "backward_euler") return IntegrationMethod::kBackwardEuler;
  if (name == "tustin") return IntegrationMethod::kTustin;
  throw InputError("unknown integration method '" + name + "'");
}

}  // namespace aerotune
