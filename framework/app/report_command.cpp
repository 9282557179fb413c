/// \file
/// `bench report`: comparison tables from the results database, and plots with gnuplot.

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "framework/app/cli.hpp"
#include "framework/catalog.hpp"
#include "framework/core/error.hpp"
#include "framework/report/report.hpp"
#include "framework/report/table_format.hpp"
#include "framework/results/database.hpp"

namespace wb {
namespace {

struct ReportCommandOptions {
  std::string db = "results/results.db";
  std::string experiment;
  std::string format = "table";
  std::string metrics;
  std::string scenarios;
  std::string methods;
  std::string run;
  bool wide = false;
  std::string spread = "sd";
  bool by_run = false;
  bool means = false;
  std::string plots;
  std::string plot_formats = "png,svg";
  int plot_runs = 0;
  std::string gnuplot = "gnuplot";
  std::string out;
};

/// The file `--out DIR` writes for a format.
std::string OutFileName(const std::string& format) {
  if (format == "html") return "report.html";
  if (format == "markdown") return "report.md";
  if (format == "csv") return "report.csv";
  if (format == "latex") return "report.tex";
  return "report.txt";
}

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

[[nodiscard]] int RunReport(const ReportCommandOptions& opt) {
  ResultsDb db(opt.db, ResultsDb::Mode::kReadOnly);
  if (!opt.plots.empty()) {
    PlotOptions plot;
    plot.experiment = opt.experiment;
    plot.directory = opt.plots;
    plot.formats = SplitList(opt.plot_formats);
    plot.max_runs = opt.plot_runs;
    plot.gnuplot = opt.gnuplot;
    const auto files = WritePlots(db, plot);
    for (const auto& f : files) std::cerr << "wrote " << f << '\n';
    if (files.empty()) std::cerr << "nothing to plot\n";
    return 0;
  }
  if (opt.format == "none") return 0;  // as in `bench run`: no table
  ReportOptions report;
  report.scenes = &BuiltinScenes();
  report.experiment = opt.experiment;
  report.format = opt.format;
  report.metrics = SplitList(opt.metrics);
  report.scenarios = SplitList(opt.scenarios);
  report.methods = SplitList(opt.methods);
  report.run = opt.run;
  report.wide = opt.wide;
  report.width = TerminalWidth();
  report.spread = ParseSpreadStyle(opt.spread);
  if (opt.by_run || opt.means) report.by_run = opt.by_run;
  report.method_catalog = &BuiltinMethods();
  report.gnuplot = opt.gnuplot;
  if (opt.out.empty()) {
    WriteReport(db, report, std::cout);
    return 0;
  }
  const std::filesystem::path dir(opt.out);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    throw EnvironmentError("--out: cannot create '" + opt.out + "': " + ec.message(),
                           "check the directory's permissions and free space");
  }
  if (opt.format == "html") report.plot_directory = (dir / "plots").string();
  const std::filesystem::path file = dir / OutFileName(opt.format);
  std::ostringstream text;
  WriteReport(db, report, text);
  std::ofstream out(file);
  out << text.str();
  out.close();
  if (!out) throw WriteError(file.string(), "--out");
  std::cerr << "wrote " << file.string() << '\n';
  return 0;
}

}  // namespace

void AddReportCommand(CLI::App& app, CliState& state) {
  auto* report = app.add_subcommand("report", "Comparison tables and plots from the database");
  auto opt = std::make_shared<ReportCommandOptions>();
  report->add_option("--db", opt->db, "results database")->capture_default_str();
  report->add_option("--experiment", opt->experiment, "experiment name (default: all)");
  report->add_option("--format", opt->format, "table format (latex: booktabs tables for papers; none: no table)")
      ->check(CLI::IsMember({"table", "markdown", "csv", "latex", "html", "none"}))
      ->capture_default_str();
  report->add_option("--metrics", opt->metrics,
                     "comma-separated metric columns (default: F_I_mean, T_I_mean, gamma_mean, "
                     "F_I_rmse, T_I_rmse, failures, solve_ns_median)");
  report->add_flag("--wide", opt->wide,
                   "more default columns (maxima, false_disagreement_rate, "
                   "plausibility_violation_max, solve_ns_p95) and no terminal width limit; "
                   "otherwise text tables fit COLUMNS or the terminal (100 when unknown)");
  report->add_option("--scenario", opt->scenarios, "only these scenarios (comma-separated)");
  report->add_option("--method", opt->methods,
                     "only these methods (comma-separated labels or ids)");
  report->add_option("--run", opt->run,
                     "only this run label, or the runs with all of its key=value parts "
                     "(e.g. seed=2 or alpha_peak=0.5)");
  report
      ->add_option("--spread", opt->spread,
                   "beside a mean over replicate runs (seeds, repetitions): sd = ± standard "
                   "deviation, ci = ± half-width of the 95 % Student-t interval, both, none; "
                   "CSV always has METRIC_sd, METRIC_ci95_low, METRIC_ci95_high")
      ->check(CLI::IsMember({"none", "sd", "ci", "both"}))
      ->capture_default_str();
  auto* by_run = report->add_flag(
      "--by-run", opt->by_run,
      "one row per (method, run) instead of run means (default: the experiment's report.by_run)");
  report->add_flag("--means", opt->means, "one row per method, the mean over the entry's runs")
      ->excludes(by_run);
  report->add_option("--plots", opt->plots, "render plots (PNG, SVG) into this directory");
  report->add_option("--plot-format", opt->plot_formats, "comma-separated: png, svg")
      ->capture_default_str();
  report
      ->add_option("--plot-runs", opt->plot_runs,
                   "time-series plots for at most this many runs per scene entry and scenario "
                   "(0: every run)")
      ->capture_default_str();
  report->add_option("--gnuplot", opt->gnuplot, "gnuplot executable")->capture_default_str();
  report->add_option("--out", opt->out,
                     "write DIR/report.html (.md, .csv, .txt) instead of standard output; html "
                     "keeps its figures' SVG, .gp and .dat files in DIR/plots");
  report->callback([opt, &state] { state.exit_code = RunReport(*opt); });
}

}  // namespace wb
