#pragma once
/// \file
/// Rendering of comparison tables that are already reduced to text cells: aligned text fitted
/// to a terminal width (two-line headers with units, columns that do not fit listed below the
/// table), Markdown and LaTeX (booktabs); metric headings with units; the spread of a mean over
/// replicate runs (standard deviation and the 95 % Student-t interval).

#include <cstddef>
#include <ostream>
#include <string>
#include <vector>

namespace wb {

/// A column heading: a readable name ("F_I mean") and its unit ("N"; empty when none).
struct MetricHeading {
  std::string name;
  std::string unit;

  /// "F_I mean [N]", or the name alone without a unit.
  std::string Label() const { return unit.empty() ? name : name + " [" + unit + "]"; }
};

/// The heading of an aggregate metric (results/README.md's metric table): "F_I_mean" →
/// {"F_I mean", "N"}, "solve_ns_median" → {"solve p50", "ns"}; an unknown metric keeps its name.
MetricHeading HeadingOf(const std::string& metric);

/// Which spread the human formats show beside a mean over replicate runs.
enum class SpreadStyle {
  kNone,  ///< the mean only
  kSd,    ///< ± the sample standard deviation
  kCi,    ///< ± the half-width of the 95 % Student-t interval of the mean
  kBoth,  ///< both
};

/// Parses "none", "sd", "ci" or "both"; throws InputError (option `--spread`) otherwise.
SpreadStyle ParseSpreadStyle(const std::string& text);

/// The two-sided 95 % quantile t_{0.975, dof} of Student's t distribution: tabulated for
/// dof ≤ 30, the Cornish–Fisher expansion in 1/dof beyond (error below 1e-4 there); NaN for
/// dof < 1.
double StudentT975(int dof);

/// Mean, sample standard deviation and 95 % Student-t interval of the finite `values`
/// (mean ± t_{0.975, n−1} s / √n); sd and interval are NaN for fewer than two values.
struct Spread {
  int n = 0;
  double mean = 0.0;
  double sd = 0.0;
  double ci_low = 0.0;
  double ci_high = 0.0;

  /// Half-width of the interval, t_{0.975, n−1} s / √n.
  double HalfWidth() const { return 0.5 * (ci_high - ci_low); }
};
Spread SpreadOf(const std::vector<double>& values);

/// One cell: its text and, for a mean over replicates, the texts of its spread (empty if none).
struct TextCell {
  std::string value;
  std::string sd;  ///< standard deviation
  std::string ci;  ///< half-width of the 95 % interval
};

/// A table reduced to text: two label columns (method, run or runs), then the metrics.
struct TextTable {
  std::string title;
  std::vector<std::string> captions;  ///< lines above the table
  std::vector<MetricHeading> headings;
  std::vector<std::string> keys;  ///< per column, the name to choose it by (`--metrics`)
  std::vector<std::vector<TextCell>> rows;
  std::vector<std::string> notes;  ///< lines below the table
};

/// How to lay out the text formats.
struct TextLayout {
  std::size_t width = 0;  ///< terminal width in columns; 0 = no limit
  SpreadStyle spread = SpreadStyle::kSd;
};

/// The width the text tables are fitted to: `COLUMNS` when set to a positive number, else the
/// terminal's width (TIOCGWINSZ) when standard output is a terminal, else 100.
std::size_t TerminalWidth();

/// Aligned text: names over units in two header lines, label columns left-aligned, numbers
/// right-aligned; a row with a spread is followed by a "± sd" and/or "± 95% t" line. Metric
/// columns that would pass `layout.width` are left out and named in a line below the table.
void PrintTextTable(const TextTable& t, const TextLayout& layout, bool first, std::ostream& out);

/// A Markdown table under a `###` title; a spread is written into the cell ("1.2 ± 0.03").
void PrintMarkdownTable(const TextTable& t, const TextLayout& layout, bool first,
                        std::ostream& out);

/// `text` with LaTeX's special characters escaped (\_ \& \% \$ \# \{ \} and the rest).
std::string LatexEscape(const std::string& text);

/// A LaTeX `table` with a booktabs `tabular` (\toprule, \midrule, \bottomrule), the title and
/// captions as \caption, units in the headings, spreads as "1.2 $\pm$ 0.03", notes below.
void PrintLatexTable(const TextTable& t, const TextLayout& layout, std::ostream& out);

}  // namespace wb
