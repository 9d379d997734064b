// aerotune blocks [TYPE]: the block library. Without a type, one line per
// block type; with one, its reference: ports, options, parameters with
// their defaults, equations and discretisation (docs/blocks.md is the long
// form).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <sstream>
#include <string>

#include "aerotune/blocks/factory.hpp"
#include "cli/commands.hpp"
#include "cli/output.hpp"

namespace aerotune::cli {

namespace {

std::string number(double v) {
  if (v <= -1e300) return "-inf";
  if (v >= 1e300) return "inf";
  return format_exact(v);
}

std::string list_text() {
  std::size_t width = 0;
  for (const auto& t : block_types()) width = std::max(width, t.type.size());
  std::ostringstream os;
  for (const auto& t : block_types()) {
    os << fmt::format("{:<{}}  {}\n", t.type, width, t.summary);
  }
  os << "\n'aerotune blocks TYPE' prints a block's reference; docs/blocks.md has them all.\n";
  return os.str();
}

std::string reference_text(const BlockTypeInfo& t) {
  std::ostringstream os;
  os << t.type << ": " << t.summary << "\n\n";
  os << "inputs:  " << fmt::format("{}", fmt::join(t.inputs, ", ")) << "\n";
  os << "outputs: " << fmt::format("{}", fmt::join(t.outputs, ", ")) << "\n";
  if (!t.options.empty()) {
    os << "\noptions (under `options:`; the ports and parameters above and below are the "
          "defaults'):\n";
    for (const auto& o : t.options) {
      os << fmt::format("  {} (default {}{}): {}\n", o.name, o.default_value,
                        o.choices.empty() ? "" : fmt::format("; {}", fmt::join(o.choices, " | ")),
                        o.description);
    }
  }
  if (!t.parameters.empty()) {
    os << "\nparameters (under `parameters:`; `start:` tunes one, `value:` fixes it):\n";
    for (const auto& p : t.parameters) {
      std::string state = p.tunable ? "tunable" : "fixed";
      if (p.tunable && (p.lower > -1e300 || p.upper < 1e300)) {
        state += fmt::format(" in [{}, {}]", number(p.lower), number(p.upper));
      }
      os << fmt::format("  {} = {}{} ({}): {}\n", p.name, number(p.value),
                        p.unit.empty() ? "" : " " + p.unit, state, p.description);
    }
  }
  os << "\n" << t.reference << "\n";
  os << "\nExported to C as x[k+1] = A x[k] + B u[k], y[k] = C x[k] + D u[k] (the gains header's "
        "_SS_ matrices), single-input filters also as difference equations.\n";
  return os.str();
}

}  // namespace

void register_blocks_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("blocks", "List the block types, or print one block's reference");
  auto type = std::make_shared<std::string>();
  cmd->add_option("TYPE", *type, "A block type (e.g. pid)");
  cmd->callback([=] {
    write_file_atomically("-", type->empty() ? list_text() : reference_text(block_type(*type)));
  });
}

}  // namespace aerotune::cli
