// Identified-model files (YAML or JSON, one schema; see docs/model-format.md).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "aerotune/lti/parametric_state_space.hpp"
#include "aerotune/lti/state_space.hpp"

namespace aerotune {

// Value of the required top-level key `format` in every model file.
inline constexpr char kModelFormat[] = "aerotune-model/1";

struct ModelMetadata {
  std::string vehicle;
  std::string condition;    // flight condition, e.g. "hover"
  std::string source;       // publication / data set the numbers come from
  std::string description;
  std::map<std::string, std::string> extra;  // any further string fields under metadata.extra
};

struct Model {
  std::string name;
  std::string path;  // file it was read from ("" when built in code)
  ModelMetadata metadata;
  // The model; for a parametric one, at its parameters' values.
  StateSpace system;
  // A parametric model's parameters and structure (`parameters:` in the
  // file, or the model a sample file names); nullopt for numbers only.
  std::optional<ParametricStateSpace> parametric;
  // A sample file: the parametric model file it samples (resolved path).
  std::string sample_of;
  // Free-text descriptions from the file, parallel to system.states(),
  // inputs() and outputs() ("" where the file gives none).
  std::vector<std::string> state_descriptions;
  std::vector<std::string> input_descriptions;
  std::vector<std::string> output_descriptions;
};

// Reads and validates a model file; throws InputError naming the file, the
// line and the key path on any problem (see docs/model-format.md).
Model load_model_file(const std::string& path);
// Same, from text; `source` names it in messages.
Model parse_model(const std::string& text, const std::string& source);

// The model as a model file (YAML) that parse_model reads back to the same
// model, bit for bit: numbers written shortest round-trip, a parametric
// model's entries as their expressions and its parameters with their
// bounds, flags and uncertainty (an `sd` uncertainty with its box_sigmas).
// `header` is written first as comment lines. A sample file is written as
// the model it stands for.
std::string model_file_text(const Model& model, const std::string& header = "");

}  // namespace aerotune
