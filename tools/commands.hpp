#pragma once
// The subcommands of `pursuit`: each takes its own CLI11 sub-app and returns the exit code.

#include <CLI/CLI.hpp>

#include <functional>

namespace pursuit::tools {

/// A subcommand: registers its flags on `sub` and returns the function that runs it.
using Command = std::function<int()>;

Command add_run_command(CLI::App& sub);
Command add_sweep_command(CLI::App& sub);
Command add_slurm_run_command(CLI::App& sub);
Command add_bench_command(CLI::App& sub);
Command add_ctl_command(CLI::App& sub);
Command add_human_command(CLI::App& sub);
Command add_view_command(CLI::App& sub);
Command add_replay_command(CLI::App& sub);
Command add_config_command(CLI::App& sub);
Command add_security_command(CLI::App& sub);
Command add_shm_clean_command(CLI::App& sub);

}  // namespace pursuit::tools
