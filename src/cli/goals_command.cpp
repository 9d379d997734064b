// aerotune goals [KIND]: the goal kinds, one line each (docs/goals.md has
// every formula, key and default).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <sstream>
#include <string>

#include "aerotune/core/error.hpp"
#include "aerotune/goals/goal_factory.hpp"
#include "cli/commands.hpp"
#include "cli/output.hpp"

namespace aerotune::cli {

void register_goals_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("goals", "List the goal kinds with a one-line summary each");
  auto kind = std::make_shared<std::string>();
  cmd->add_option("KIND", *kind, "A goal kind (e.g. gain)");
  cmd->callback([=] {
    const auto& kinds = goal_kinds();
    const auto& summaries = goal_kind_summaries();
    std::ostringstream os;
    if (!kind->empty()) {
      default_goal_config(*kind);  // InputError with did-you-mean for an unknown kind
      const auto i = static_cast<std::size_t>(std::find(kinds.begin(), kinds.end(), *kind) - kinds.begin());
      os << kinds[i] << ": " << summaries[i] << "\n(docs/goals.md#" << kinds[i]
         << ": formula, keys, defaults, example)\n";
    } else {
      std::size_t width = 0;
      for (const auto& k : kinds) width = std::max(width, k.size());
      for (std::size_t i = 0; i < kinds.size(); ++i) os << fmt::format("{:<{}}  {}\n", kinds[i], width, summaries[i]);
      os << "\ndocs/goals.md gives every goal's formula, keys, defaults and an example.\n";
    }
    write_file_atomically("-", os.str());
  });
}

}  // namespace aerotune::cli
