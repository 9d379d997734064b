#include "spec/tuning_spec_sections.hpp"

namespace aerotune::spec {

void parse_remaining_sections(const YamlNode& root, TuningSpec& spec) {
  parse_goal_section(root, spec);
  parse_tuning_section(root, spec);
  // The goals' frequency grid is the spec's.
  FrequencyGridOptions& g = spec.goal_context.grid;
  g.from_hz = spec.grid.from_hz;
  g.to_hz = spec.grid.to_hz ? *spec.grid.to_hz : 0.0;
  g.points = spec.grid.points;
}

}  // namespace aerotune::spec
