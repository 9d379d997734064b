// aerotune spec expand SPEC: the architecture with its template expanded.
#include <CLI/CLI.hpp>
#include <string>

#include "aerotune/problem/tuning_spec.hpp"
#include "cli/commands.hpp"
#include "cli/output.hpp"

namespace aerotune::cli {

void register_spec_commands(CLI::App& app) {
  auto* spec = app.add_subcommand("spec", "Inspect tuning specs");
  spec->require_subcommand(1);
  auto* expand = spec->add_subcommand("expand", "Print the architecture with its template expanded (explicit blocks and signals)");
  auto path = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  expand->add_option("SPEC", *path, "Tuning spec (YAML)")->required();
  expand->add_option("-o,--output", *out, "Write here (atomically) instead of stdout");
  expand->callback([=] {
    check_output_directory(*out, "expanded spec");
    const TuningSpec s = load_tuning_spec(*path);
    std::string text = "# " + s.path + " with its architecture expanded\n";
    text += diagram_to_yaml(s.diagram);
    write_file_atomically(out->empty() ? "-" : *out, text);
  });
}

}  // namespace aerotune::cli
