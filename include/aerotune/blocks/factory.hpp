// Makes blocks from a data description (the spec's `architecture:` section),
// and lists the block types with their ports and parameters for docs and
// `aerotune spec expand`.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "aerotune/blocks/block.hpp"
#include "aerotune/lti/state_space.hpp"

namespace aerotune {

// Overrides of one parameter's defaults; unset fields keep the default.
struct ParameterOverride {
  std::string name;              // local parameter name, e.g. "kP"
  std::optional<double> value;   // the fixed value, or the start value when tunable
  std::optional<bool> tunable;
  std::optional<double> lower;   // bounds (tunable only; default unbounded or the type's)
  std::optional<double> upper;
  std::string unit;              // when given, must equal the parameter's unit (a check)
  std::string location;          // "file:line: key.path" prefix for messages; may be empty
};

struct BlockSpec {
  std::string type;        // one of block_type_names()
  std::string name;        // instance name, e.g. "roll.pid"
  double sample_time = 0;  // s, > 0: the controller's sample time
  std::vector<ParameterOverride> parameters;
  // sum only: one sign (+1/-1) per input, and optionally the input port
  // names (default in1, in2, ...). Names without signs mean all +1.
  std::vector<double> signs;
  std::vector<std::string> input_names;
  std::optional<StateSpace> model;  // plant only
  // Structural options (block_options.hpp): the block's form, orders, size.
  std::vector<BlockOption> options;
  std::string location;             // "file:line: key.path" prefix for messages; may be empty
};

// Throws InputError (prefixed with the context) for an unknown type,
// option or parameter name (with did-you-mean), a field the type does not
// take, a value the block cannot realise, a unit mismatch, or bad bounds.
std::unique_ptr<Block> make_block(const BlockSpec& spec);

struct BlockTypeInfo {
  std::string type;
  std::string summary;               // one line: what the block computes
  std::vector<std::string> inputs;   // port names ("<model inputs>" for plant, "in1.." for sum)
  std::vector<std::string> outputs;
  std::vector<Parameter> parameters;  // defaults: value, tunable, bounds, unit, description
  std::vector<BlockOptionInfo> options = {};  // structural options with their defaults
  // The block's reference: equations, discretisation, states (docs/blocks.md).
  std::string reference = {};
};

// Every block type, in a fixed order.
const std::vector<BlockTypeInfo>& block_types();
std::vector<std::string> block_type_names();
// Throws InputError with did-you-mean for an unknown type.
const BlockTypeInfo& block_type(const std::string& type);

}  // namespace aerotune
