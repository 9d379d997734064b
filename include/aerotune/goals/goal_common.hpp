// Fields every goal kind's configuration shares, and the name resolution
// (models, loops, signals) the factories do against an Architecture.
#pragma once

#include <string>
#include <vector>

#include "aerotune/architecture/architecture.hpp"

namespace aerotune {

struct GoalCommon {
  std::string name;                 // name in reports; "" = the goal's kind
  bool hard = true;                 // hard: must be <= 1; soft: minimised
  std::vector<std::string> models;  // model names the goal applies to; empty = every model
  std::string location;             // "file:line: key.path" prefix for error messages; may be ""
};

// Model indices of `common.models` (every model when empty), in the given
// order. Throws InputError (with did-you-mean) for an unknown or repeated name.
std::vector<int> resolve_models(const GoalCommon& common, const Architecture& architecture);

// Indices into architecture.diagram().axes of `names`; when empty, every
// loop for which `usable(loop)` holds. Throws InputError for an unknown
// (did-you-mean) or repeated name, or a named loop that is not usable
// (`why` names what it needs, e.g. "feedforward output").
template <typename Usable>
std::vector<int> resolve_axes(const std::vector<std::string>& names,
                               const Architecture& architecture, const std::string& context,
                               Usable usable, const std::string& why);

// Checks that every signal exists (InputError with did-you-mean, prefixed
// with `context`).
void check_signals(const std::vector<std::string>& signals, const Architecture& architecture,
                   const std::string& context);

// "context: " or "" for message prefixes.
std::string location_prefix(const std::string& location);

// Implementation detail of resolve_axes.
std::vector<int> resolve_axes_impl(const std::vector<std::string>& names,
                                    const Architecture& architecture, const std::string& context,
                                    const std::vector<bool>& usable, const std::string& why);

template <typename Usable>
std::vector<int> resolve_axes(const std::vector<std::string>& names,
                               const Architecture& architecture, const std::string& context,
                               Usable usable, const std::string& why) {
  std::vector<bool> ok;
  for (const AxisSpec& loop : architecture.diagram().axes) ok.push_back(usable(loop));
  return resolve_axes_impl(names, architecture, context, ok, why);
}

}  // namespace aerotune
