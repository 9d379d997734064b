// Gains files (YAML): the tuned parameter values at full precision, the
// command-filter settings, and where they came from. Written by `tune` and
// `sweep`, read by `analyze`, `simulate`, `export`. Schema: docs/gains-format.md.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "aerotune/architecture/architecture.hpp"

namespace aerotune {

struct GoalRecord {
  std::string name;
  std::string kind;
  std::string model;
  bool hard = false;
  double value = 0.0;  // normalised, <= 1 met; may be +inf
};

struct CommandFilterRecord {
  std::string axis;
  double wn_hz = 0.0;
  double zeta = 0.0;
  std::string location;  // "file:line: key.path" when read from a file
};

// A model a worst-case tune added to the set: the uncertain model `of` at
// the worst point found (only the uncertain parameters' values).
struct ModelSampleRecord {
  std::string name;
  std::string of;
  std::vector<std::pair<std::string, double>> values;
  std::string location;  // "file:line: worst_case_models[i]" when read from a file
};

struct GainsFile {
  // Provenance.
  std::string spec_path;
  std::string spec_hash;  // content_hash() of the spec file's bytes
  std::vector<std::string> models;
  std::string engine_version;
  std::optional<std::uint64_t> seed;
  std::string backend;
  std::string created_utc;  // ISO 8601
  // Result summary (absent when the file was written by hand).
  std::optional<double> soft, hard;
  std::optional<bool> feasible;
  std::vector<GoalRecord> goals;
  std::vector<CommandFilterRecord> command_filters;
  // The models a worst-case tune added (their names are in `models` too).
  std::vector<ModelSampleRecord> worst_case_models;
  // Every parameter by global name, in architecture order.
  std::vector<std::pair<std::string, double>> parameters;
  // Where they were read (1-based lines; 0 when not read from a file), for
  // apply_gains' messages: the `parameters:` key and each entry.
  int parameters_line = 0;
  std::vector<int> parameter_lines;
};

// Non-cryptographic content hash for provenance: "fnv1a64:<16 hex digits>".
std::string content_hash(const std::string& bytes);

// YAML text of a gains file; parameter values print in the shortest form
// that reads back to the same double.
std::string format_gains_file(const GainsFile& gains);

// Throws InputError (file:line: key path) for malformed files, unknown keys,
// non-finite parameter values.
GainsFile load_gains_file(const std::string& path);
GainsFile parse_gains_file(const std::string& text, const std::string& source);

// Sets the architecture's parameters from the file. Every tunable parameter
// must be present; fixed ones present in the file override the spec's value
// (the sweep moves wn). Throws InputError naming the file (and the line,
// when the file was read by parse_gains_file) for an unknown
// parameter (with did-you-mean), a missing tunable one, or a value the block
// cannot take. The architecture is unchanged on error.
void apply_gains(const GainsFile& gains, const std::string& source, Architecture& architecture);

// The architecture's current values as a gains file (parameters and command
// filters filled; provenance left to the caller).
GainsFile gains_from_architecture(const Architecture& architecture);

}  // namespace aerotune
