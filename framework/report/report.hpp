#pragma once
/// \file
/// Reports from the results database (`bench report`): comparison tables (methods × metrics for
/// each experiment, scene entry and scenario, with the ground truth beside them) as an aligned
/// text table fitted to the terminal's width, Markdown, CSV, LaTeX (booktabs) or HTML, with
/// units in the headings and, for means over replicate runs, their spread; and plots of the
/// paper's figure kinds rendered with gnuplot to PNG and SVG. Runs of different scene entries are
/// never averaged or drawn together.
///
/// CSV carries every digit (shortest round-trip text) and NULL as an empty cell; the human
/// formats print 4 significant digits and show a value below the noise floor (1e-9 × the
/// largest applied ½Σ‖f_i‖ or ½Σ‖t_o,i‖ of the row's runs, 1e-9 for γ) as 0, stating the
/// floor above each table.

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "framework/catalog.hpp"
#include "framework/report/table_format.hpp"
#include "framework/results/database.hpp"
#include "framework/scene.hpp"

namespace wb {

/// The columns of the comparison table when none are chosen: a set that fits 100 columns.
const std::vector<std::string>& DefaultReportMetrics();

/// The columns with `--wide`: the default set plus maxima, false disagreement, plausibility
/// and the 95th percentile of the solve time.
const std::vector<std::string>& WideReportMetrics();

/// What to tabulate.
struct ReportOptions {
  std::string experiment;            ///< experiment name; empty = every experiment
  std::string format = "table";      ///< table | markdown | csv | latex | html
  std::vector<std::string> metrics;  ///< columns; empty = DefaultReportMetrics()
  /// One row per (method, run) instead of the mean over each entry's runs; unset: as the
  /// experiment's `report.by_run` (from its newest stored definition).
  std::optional<bool> by_run;
  /// Scene catalogue whose RowRelation entries mark the rows that are not fair contests
  /// ("(=truth)", "(def)", "(=ref)", with a note below the table; CSV: a `relation` column);
  /// no marks when null.
  const SceneCatalog* scenes = nullptr;
  std::vector<std::string> scenarios;  ///< only these scenarios; empty = all
  std::vector<std::string> methods;    ///< only these method labels or ids; empty = all
  std::string run;  ///< only this run label, or the runs with all its `key=value` parts
  /// Text tables are fitted to this many columns (metric columns that do not fit are named
  /// below the table); 0 = no limit. TerminalWidth() gives the terminal's.
  std::size_t width = 0;
  /// WideReportMetrics() when no metrics are chosen, and no width limit.
  bool wide = false;
  /// The spread shown beside a mean over replicate runs (seeds, repetitions) in the human
  /// formats; CSV always carries the standard deviation and the 95 % interval.
  SpreadStyle spread = SpreadStyle::kSd;
  /// html: method catalogue whose entries (name, citation, summary, invariance note) the page
  /// lists for the methods of the report; none when null.
  const MethodCatalog* method_catalog = nullptr;
  /// html: directory the figures are rendered into (kept with their .gp and .dat files); a
  /// temporary directory, removed afterwards, when empty.
  std::string plot_directory;
  std::string gnuplot = "gnuplot";  ///< html: gnuplot executable for the figures
};

/// Writes the comparison tables, one per (experiment, scene entry, scenario), each with the
/// scene's truth and, where the scene has one, its reference (a row "reference", never mixed
/// into a truth-based column). Format html writes one self-contained page (see WriteHtmlPage).
/// Throws InputError for an unknown format, metric or experiment, and for a filter that matches
/// nothing.
void WriteReport(ResultsDb& db, const ReportOptions& options, std::ostream& out);

/// What to plot.
struct PlotOptions {
  std::string experiment;                          ///< empty = every experiment
  std::string directory;                           ///< output directory (created)
  std::vector<std::string> formats{"png", "svg"};  ///< image formats
  /// Time-series plots for at most this many runs per entry and scenario; 0 = every run.
  int max_runs = 0;
  std::string gnuplot = "gnuplot";  ///< gnuplot executable
};

/// Renders the plots, titled by scene entry and scenario ("walker, obstacle — internal force
/// F_I(t)"). Per run of a time-series entry [Donner2018 Fig. 10, 11, 13]: F_I(t) and T_I(t) per
/// method with the truth and the scene's reference, γ(t), the load shares α_f,i, α_t,i and
/// energy share β_i, the energy shares β_lin,i and β_rot,i, the object's trajectory (CoM
/// position and heading) and the applied forces and torques per effector (components that stay
/// zero left out; per-effector figures for at most 8 effectors). Per entry: error vs each
/// numeric parameter swept in it (one curve per method and combination of the entry's other
/// swept parameters; paired parameters share a plot). Per experiment: solve time vs n (log-log,
/// from the runs and from the `timings` table). Methods are drawn in a colour-blind-safe
/// palette with a dash pattern, width and marker each, so curves that coincide stay visible.
/// Writes `NAME.dat` and `NAME.gp` beside each image; the script names its files relative to
/// the directory, so `gnuplot NAME.gp` run there re-renders it. Returns the image files
/// written; throws InputError when gnuplot fails.
std::vector<std::string> WritePlots(ResultsDb& db, const PlotOptions& options);

}  // namespace wb
