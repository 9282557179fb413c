#pragma once
/// \file
/// The `bench` command line (SPEC §6). Each subcommand lives in its own `*_command.cpp` and adds
/// itself to the CLI11 app through the function declared here.

#include <CLI/CLI.hpp>

namespace wb {

/// Parses `argv`, runs the chosen subcommand, and returns the process exit code: 0 on success,
/// 1 when some input item failed, 2 on bad usage or input (message on stderr). Exceptions stop
/// here and in the runner's per-cell guard only.
int RunCli(int argc, char** argv);

/// Exit code a subcommand sets for the process (written by the subcommand's callback).
struct CliState {
  int exit_code = 0;
};

/// `bench list methods|scenes [--verbose]`.
void AddListCommand(CLI::App& app, CliState& state);
/// `bench decompose --method ID [--param k=v]… [--input FILE|-] [--output FILE|-]`.
void AddDecomposeCommand(CLI::App& app, CliState& state);

}  // namespace wb
