// Private: the spec's top-level keys, and the parsers of the sections that
// belong to the upper layers (goals, tuning options).
#pragma once

#include <string>
#include <vector>

#include "aerotune/spec/tuning_spec.hpp"
#include "spec/yaml_reader.hpp"

namespace aerotune::spec {

inline const std::vector<std::string> kTopLevelKeys = {
    "aerotune", "name", "description", "models", "architecture", "frequency_grid", "goals", "tuning"};

// Parses `goals` and `tuning` into the spec (after the frequency grid).
void parse_remaining_sections(const YamlNode& root, TuningSpec& spec);
// `goals:` (src/spec/goal_section.cpp), then the implicit stability goal.
void parse_goal_section(const YamlNode& root, TuningSpec& spec);
// `tuning:` (src/spec/tuning_section.cpp).
void parse_tuning_section(const YamlNode& root, TuningSpec& spec);

}  // namespace aerotune::spec
