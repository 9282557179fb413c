/// \file
/// `bench compare`: the same cells of two experiments, databases or code versions side by side,
/// with a Mann–Whitney U test on solve times; `--fail-on-regression` makes it a regression check.

#include <iostream>
#include <memory>
#include <sstream>

#include "framework/app/cli.hpp"
#include "framework/report/compare.hpp"

namespace wb {
namespace {

struct CompareCommandOptions {
  CompareOptions compare;
  std::string metrics;
  std::string format = "table";
  bool fail_on_regression = false;
};

[[nodiscard]] int RunCompare(CompareCommandOptions& opt) {
  std::stringstream in(opt.metrics);
  for (std::string m; std::getline(in, m, ',');) {
    if (!m.empty()) opt.compare.metrics.push_back(m);
  }
  const Comparison comparison = Compare(opt.compare);
  WriteComparison(comparison, opt.compare, opt.format, std::cout);
  return opt.fail_on_regression && comparison.regressions > 0 ? 1 : 0;
}

}  // namespace

void AddCompareCommand(CLI::App& app, CliState& state) {
  auto* cmd = app.add_subcommand(
      "compare",
      "Compare two experiments, databases or code versions of the same cells: per run, method and "
      "metric both values and their difference; solve times with a two-sided Mann-Whitney U test "
      "(normal approximation, tie-corrected) over the repetitions' solve_ns_median when both sides "
      "have >= 2 repetitions, else over the per-sample solve times stored in series.solve_ns. "
      "Without a baseline option the baseline is the newest other code version of the same cells "
      "in the same database.");
  auto opt = std::make_shared<CompareCommandOptions>();
  opt->compare.contender.db = "results/results.db";
  cmd->add_option("--db", opt->compare.contender.db, "contender database")->capture_default_str();
  cmd->add_option("--experiment", opt->compare.contender.experiment,
                  "contender experiment (default: the only one in the database)");
  cmd->add_option("--code-version", opt->compare.contender.code_version,
                  "contender code version (default: the experiment's current cells)");
  cmd->add_option("--baseline-db", opt->compare.baseline.db, "baseline database (default: --db)");
  cmd->add_option("--baseline-experiment", opt->compare.baseline.experiment,
                  "baseline experiment (default: --experiment)");
  cmd->add_option("--baseline-code-version", opt->compare.baseline.code_version,
                  "baseline code version (default: the newest other one stored, when database "
                  "and experiment are the same)");
  cmd->add_option("--metrics", opt->metrics,
                  "comma-separated metrics (default: F_I_mean,T_I_mean,F_I_rmse,T_I_rmse,"
                  "gamma_mean,failures,not_applicable,solve_ns_median,solve_ns_p95)");
  cmd->add_option("--alpha", opt->compare.alpha, "significance level of the U test")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--threshold", opt->compare.threshold,
                  "relative slow-down of a significant timing that counts as a regression")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_flag("--fail-on-regression", opt->fail_on_regression,
                "exit with status 1 when a timing is a regression");
  cmd->add_flag("--list-versions", opt->compare.list_versions,
                "list the code versions stored for the contender experiment's cells");
  cmd->add_option("--format", opt->format, "output format")
      ->check(CLI::IsMember({"table", "csv"}))
      ->capture_default_str();
  cmd->callback([opt, &state] { state.exit_code = RunCompare(*opt); });
}

}  // namespace wb
