// Each subcommand lives in its own file and registers itself on the app.
// Only src/cli prints; the library layers return data or throw.
#pragma once

#include <CLI/CLI.hpp>

namespace aerotune::cli {

// Each register_* adds one subcommand (or a group) to `app`. The callback
// runs the command; it throws aerotune::Error on failure (main maps that to
// the exit code) and returns normally on success.
void register_model_commands(CLI::App& app);
// aerotune relay (src/cli/relay_command.cpp).
void register_relay_command(CLI::App& app);
// aerotune fsf (src/cli/fsf_command.cpp).
void register_fsf_command(CLI::App& app);
// aerotune spec expand (src/cli/spec_command.cpp).
void register_spec_commands(CLI::App& app);
// aerotune analyze (src/cli/analyze_command.cpp).
void register_analyze_command(CLI::App& app);
// aerotune export (src/cli/export_command.cpp).
void register_export_command(CLI::App& app);
// aerotune tune (src/cli/tune_command.cpp).
void register_tune_command(CLI::App& app);
// aerotune montecarlo (src/cli/montecarlo_command.cpp).
void register_montecarlo_command(CLI::App& app);
// aerotune sweep (src/cli/sweep_command.cpp).
void register_sweep_command(CLI::App& app);
// aerotune simulate (src/cli/simulate_command.cpp).
void register_simulate_command(CLI::App& app);
// aerotune report (src/cli/report_command.cpp).
void register_report_command(CLI::App& app);
// aerotune excite (src/cli/excite_command.cpp).
void register_excite_command(CLI::App& app);
// aerotune frf (src/cli/frf_command.cpp).
void register_frf_command(CLI::App& app);
// aerotune fit (src/cli/fit_command.cpp).
void register_fit_command(CLI::App& app);
// aerotune blocks (src/cli/blocks_command.cpp).
void register_blocks_command(CLI::App& app);
// aerotune goals (src/cli/goals_command.cpp).
void register_goals_command(CLI::App& app);

}  // namespace aerotune::cli
