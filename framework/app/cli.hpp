#pragma once
/// \file
/// The `bench` command line. Each subcommand lives in its own `*_command.cpp` and adds
/// itself to the CLI11 app through the function declared here.

#include <CLI/CLI.hpp>

namespace wb {

/// Parses `argv`, runs the chosen subcommand, and returns the process exit code: 0 on success,
/// 1 when some input item failed, 2 on bad usage or input (message on stderr). Exceptions stop
/// here and in the runner's per-cell guard only.
[[nodiscard]] int RunCli(int argc, char** argv);

/// Exit code a subcommand sets for the process (written by the subcommand's callback).
struct CliState {
  int exit_code = 0;
};

/// `bench list methods|scenes [--verbose]`.
void AddListCommand(CLI::App& app, CliState& state);
/// `bench decompose --method ID [--param k=v]… [--input FILE|-] [--output FILE|-]`.
void AddDecomposeCommand(CLI::App& app, CliState& state);
/// `bench run FILE.toml [--set k=v]… [--db PATH] [--jobs N] [--force] [--shard i/N]`.
void AddRunCommand(CLI::App& app, CliState& state);
/// `bench report [--experiment NAME] [--format table|markdown|csv|html] [--plots DIR]`.
void AddReportCommand(CLI::App& app, CliState& state);
/// `bench query "SQL" [--db PATH]` (read-only).
void AddQueryCommand(CLI::App& app, CliState& state);
/// `bench merge OUT.db IN.db…`.
void AddMergeCommand(CLI::App& app, CliState& state);
/// `bench timing [--methods …] [--n …] [--db PATH] [--benchmark_*…]`.
void AddTimingCommand(CLI::App& app, CliState& state);
/// `bench analyze RECORDING.csv --grasp DESCRIPTION.toml …` (recorded sensor data).
void AddAnalyzeCommand(CLI::App& app, CliState& state);
/// `bench compare [--db A] [--baseline-db B] [--experiment E] [--baseline-code-version V] …`.
void AddCompareCommand(CLI::App& app, CliState& state);
/// `bench export-recording --scene ID --out REC.csv --grasp-out GRASP.toml …`.
void AddExportCommand(CLI::App& app, CliState& state);

}  // namespace wb
