// A block's structural options: the settings fixed when the block is made
// that decide its ports, its parameter list or its realisation's form (a
// PID's discretisation, a transfer function's orders, a gain matrix's
// size), as opposed to its parameters, which are numbers that may be tuned.
// The spec writes them under a block's `options:` key; every option has a
// default, so a block made without options is the type's default form.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace aerotune {

struct BlockOption {
  std::string name;      // e.g. "derivative_filter"
  std::string value;     // as written, e.g. "Tf" or "3"
  std::string location;  // "file:line: key.path" prefix for messages; may be empty
};

// One option a block type accepts, for `aerotune blocks TYPE` and docs.
struct BlockOptionInfo {
  std::string name;
  std::string default_value;
  std::vector<std::string> choices;  // empty: a number (described in `description`)
  std::string description;
};

// The options given to one block, read against the type's list: every
// getter throws InputError "location: block 'NAME' (TYPE): option ..." for
// a bad value, and check() rejects unknown names with a did-you-mean.
class BlockOptions {
 public:
  BlockOptions() = default;
  BlockOptions(std::vector<BlockOption> given, std::string block, std::string type,
               std::string location);

  // Throws for a name not in `known` or a name given twice.
  void check(const std::vector<BlockOptionInfo>& known) const;
  // The value of `name` (or `fallback`), one of `choices`.
  std::string choice(const std::string& name, const std::vector<std::string>& choices,
                     const std::string& fallback) const;
  // An integer in [lo, hi].
  int integer(const std::string& name, int lo, int hi, int fallback) const;
  bool has(const std::string& name) const;
  const std::vector<BlockOption>& given() const { return given_; }
  // InputError at option `name`'s location (the block's when not given).
  [[noreturn]] void fail(const std::string& name, const std::string& message) const;

 private:
  const BlockOption* find(const std::string& name) const;
  std::vector<BlockOption> given_;
  std::string block_, type_, location_;
};

// Name/value pairs a block reports back (`spec expand` writes them), only
// those that differ from the defaults.
using OptionValues = std::vector<std::pair<std::string, std::string>>;

}  // namespace aerotune
