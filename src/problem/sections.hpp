// The spec sections the problem layer reads: `goals:` into goal configs
// and `tuning:` into tune options, each validated at its line.
#pragma once

#include "aerotune/io/yaml_node.hpp"
#include "aerotune/problem/tuning_spec.hpp"

namespace aerotune::problem_detail {

using io::YamlNode;

// `goals:` (goal_section.cpp), then the implicit stability goal.
void parse_goal_section(const YamlNode& root, TuningSpec& spec);
// `tuning:` (tuning_section.cpp).
void parse_tuning_section(const YamlNode& root, TuningSpec& spec);

}  // namespace aerotune::problem_detail
