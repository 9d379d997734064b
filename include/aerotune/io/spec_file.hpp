// Tuning spec files (YAML), read into plain data: the models, the
// controller architecture (a template with an axis table, or explicit
// blocks and signals) and the frequency grid. The `goals:` and `tuning:`
// sections belong to the layers that give them meaning: they are handed on
// as located nodes, which src/problem reads into goal configs and tune
// options (problem/tuning_spec.hpp). Schema: docs/spec-format.md. Paths
// inside a spec are relative to the spec file.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "aerotune/architecture/cascaded_inner_loop.hpp"
#include "aerotune/architecture/diagram.hpp"
#include "aerotune/io/model_file.hpp"
#include "aerotune/io/yaml_node.hpp"
#include "aerotune/lti/discretize.hpp"
#include "aerotune/lti/frequency_grid.hpp"

namespace aerotune {

struct SpecModel {
  std::string name;  // as the spec names it (defaults to the model file's name)
  std::string path;  // resolved path of the model file
  Model model;
  // A sample of an uncertain model (`samples: N` on its entry): the entry's
  // model at sample `sample_index` (1-based; 0 for the model itself) of
  // the seed `sample_seed` (lti/model_parameter.hpp).
  int sample_index = 0;
  std::uint64_t sample_seed = 0;
  // `uncertainty: worst-case` on its entry: `tune` searches the model's
  // uncertainty box for the parameters that make the hard goals worst and
  // tunes on those too (uncertainty/worst_case.hpp).
  bool worst_case = false;
};

struct PlantSettings {
  DiscretizationMethod discretization = DiscretizationMethod::kZeroOrderHold;
  int computation_delay_samples = 0;  // whole samples of input delay (flight computer)
};

struct SpecFile {
  std::string path;  // the spec file as given
  std::string hash;  // content_hash() of its bytes
  std::string name;
  std::string description;
  std::vector<SpecModel> models;
  PlantSettings plant;
  // The template table when the architecture came from one (for `spec
  // expand` and the sweep, which moves wn); the expanded diagram always.
  std::optional<CascadedInnerLoopSpec> template_table;
  Diagram diagram;
  // Where each plant input and output signal is named in the file (the
  // template's actuator/angle/rate key, the explicit plant list's entry),
  // "file:line: key.path", so an error about one points at its line.
  std::map<std::string, std::string> plant_signal_locations;
  // `frequency_grid:` (to_hz 0: just below Nyquist).
  FrequencyGridOptions grid;
  // The document's root, for the sections read above this layer (set by
  // parse_spec_file).
  std::optional<io::YamlNode> root;
  // The top-level keys a spec may have.
  static const std::vector<std::string>& top_level_keys();
};

// Reads and validates a spec's files and architecture (models loaded,
// blocks built, the template expanded); throws InputError
// "file:line: key.path: message" on any problem.
SpecFile load_spec_file(const std::string& path);
SpecFile parse_spec_file(const std::string& text, const std::string& source);

// The explicit form of a diagram as spec YAML (`architecture:` section),
// loadable in place of the template (`aerotune spec expand`).
std::string diagram_to_yaml(const Diagram& diagram);

}  // namespace aerotune
