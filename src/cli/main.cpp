// aerotune command line: git-style subcommands.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>

#include "aerotune/core/error.hpp"
#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"

int main(int argc, char** argv) {
  CLI::App app{"aerotune: tune fixed-structure flight controllers against robust goals"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("aerotune ") + AEROTUNE_VERSION);

  aerotune::cli::register_model_commands(app);
  aerotune::cli::register_fsf_command(app);
  aerotune::cli::register_relay_command(app);
  aerotune::cli::register_spec_commands(app);
  aerotune::cli::register_analyze_command(app);
  aerotune::cli::register_export_command(app);
  aerotune::cli::register_tune_command(app);
  aerotune::cli::register_montecarlo_command(app);
  aerotune::cli::register_sweep_command(app);
  aerotune::cli::register_simulate_command(app);
  aerotune::cli::register_report_command(app);
  aerotune::cli::register_excite_command(app);
  aerotune::cli::register_frf_command(app);
  aerotune::cli::register_fit_command(app);
  aerotune::cli::register_blocks_command(app);
  aerotune::cli::register_goals_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Usage errors are bad input: exit 2 (help and version exit 0).
    const int code = app.exit(e);
    return code == 0 ? aerotune::cli::kExitSuccess : aerotune::cli::kExitBadInput;
  } catch (const aerotune::Error& e) {
    fmt::print(stderr, "aerotune: {}\n", e.what());
    return aerotune::cli::exit_code(e.kind());
  } catch (const std::exception& e) {
    fmt::print(stderr, "aerotune: internal error: {}\n", e.what());
    return aerotune::cli::kExitFailure;
  }
  // Output to a full disk or a closed pipe is lost without an error unless
  // the last flush is checked.
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
    fmt::print(stderr, "aerotune: cannot write to standard output: {}\n",
               errno != 0 ? std::strerror(errno) : "a write failed");
    return aerotune::cli::kExitFailure;
  }
  return aerotune::cli::kExitSuccess;
}
