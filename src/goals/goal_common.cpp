#include "aerotune/goals/goal_common.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"

namespace aerotune {

std::string location_prefix(const std::string& location) {
  return location.empty() ? std::string() : location + ": ";
}

std::vector<int> resolve_models(const GoalCommon& common, const Architecture& architecture) {
  std::vector<int> out;
  if (common.models.empty()) {
    for (int m = 0; m < architecture.num_models(); ++m) out.push_back(m);
    return out;
  }
  std::vector<std::string> names;
  for (int m = 0; m < architecture.num_models(); ++m) names.push_back(architecture.model_name(m));
  for (const std::string& name : common.models) {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) {
      throw InputError(fmt::format("{}unknown model '{}'{}", location_prefix(common.location), name,
                                   did_you_mean(name, names)));
    }
    const int m = static_cast<int>(it - names.begin());
    if (std::find(out.begin(), out.end(), m) != out.end()) {
      throw InputError(
          fmt::format("{}model '{}' is listed twice", location_prefix(common.location), name));
    }
    out.push_back(m);
  }
  return out;
}

std::vector<int> resolve_axes_impl(const std::vector<std::string>& names,
                                    const Architecture& architecture, const std::string& context,
                                    const std::vector<bool>& usable, const std::string& why) {
  const auto& loops = architecture.diagram().axes;
  std::vector<int> out;
  if (names.empty()) {
    for (std::size_t l = 0; l < loops.size(); ++l) {
      if (usable[l]) out.push_back(static_cast<int>(l));
    }
    if (out.empty()) {
      throw InputError(fmt::format("{}no loop of the architecture has a {}",
                                   location_prefix(context), why));
    }
    return out;
  }
  std::vector<std::string> all;
  for (const AxisSpec& loop : loops) all.push_back(loop.name);
  for (const std::string& name : names) {
    const auto it = std::find(all.begin(), all.end(), name);
    if (it == all.end()) {
      throw InputError(fmt::format("{}unknown axis '{}'{}", location_prefix(context), name,
                                   did_you_mean(name, all)));
    }
    const int l = static_cast<int>(it - all.begin());
    if (std::find(out.begin(), out.end(), l) != out.end()) {
      throw InputError(fmt::format("{}axis '{}' is listed twice", location_prefix(context), name));
    }
    if (!usable[l]) {
      throw InputError(fmt::format("{}axis '{}' has no {}", location_prefix(context), name, why));
    }
    out.push_back(l);
  }
  return out;
}

void check_signals(const std::vector<std::string>& signals, const Architecture& architecture,
                   const std::string& context) {
  for (const std::string& s : signals) {
    try {
      architecture.signal_index(s);
    } catch (const InputError& e) {
      throw InputError(location_prefix(context) + e.what());
    }
  }
}

}  // namespace aerotune
