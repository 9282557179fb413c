#pragma once
/// \file
/// `bench compare`: the same cells of two experiments, two databases or two code versions side
/// by side — per (scene entry, scenario, run, method) and metric the baseline and contender
/// values and their difference — and, for solve times, a two-sided Mann–Whitney U test in the
/// manner of Google Benchmark's tools/compare.py, so a comparison can serve as a regression
/// check.
///
/// Rows are matched by their labels (entry, scenario, run without its `rep=R` part, method
/// label). A side at an older code version than its experiment's current membership is found by
/// cell identity: the cell with the same scene, scenario, scene parameters, seed, repetition,
/// method configuration and measure settings, stored with that code version.
///
/// The timing samples of a row are its repetitions' `solve_ns_median` when both sides have at
/// least two repetitions, else the per-sample solve times stored in `series.solve_ns` (ok
/// samples; every `series.every`-th sample is stored).

#include <cstddef>
#include <ostream>
#include <string>
#include <vector>

#include "framework/results/database.hpp"

namespace wb {

/// Result of a two-sided Mann–Whitney U test.
struct MannWhitneyResult {
  std::size_t n_a = 0;   ///< size of sample a
  std::size_t n_b = 0;   ///< size of sample b
  double u_a = 0.0;      ///< U statistic of sample a: R_a − n_a(n_a+1)/2
  double sigma = 0.0;    ///< tie-corrected standard deviation of U under H0
  double z = 0.0;        ///< (|U_a − n_a n_b/2| − ½) / σ, continuity-corrected, ≥ 0
  double p_value = 1.0;  ///< two-sided, normal approximation; 1 when σ = 0 or a sample is empty
};

/// Two-sided Mann–Whitney U test of samples `a` and `b`: average ranks for ties, the normal
/// approximation with the tie-corrected variance σ² = n_a n_b/12 · ((N+1) − Σ(t³−t)/(N(N−1)))
/// and a continuity correction of ½ (as scipy.stats.mannwhitneyu with method="asymptotic",
/// which compare.py calls).
[[nodiscard]] MannWhitneyResult MannWhitneyU(const std::vector<double>& a, const std::vector<double>& b);

/// One side of a comparison.
struct CompareSide {
  std::string db;            ///< database path
  std::string experiment;    ///< experiment name
  std::string code_version;  ///< "" = the cells of the experiment's current membership
};

/// What to compare and how to judge timings.
struct CompareOptions {
  CompareSide baseline;              ///< "old"
  CompareSide contender;             ///< "new"
  std::vector<std::string> metrics;  ///< empty = DefaultCompareMetrics()
  double alpha = 0.05;               ///< significance level of the U test
  double threshold = 0.05;           ///< relative slow-down that counts as a regression
  bool list_versions = false;        ///< only list the stored code versions
};

/// The metrics compared when none are chosen.
const std::vector<std::string>& DefaultCompareMetrics();

/// One compared (row, metric).
struct CompareRow {
  std::string entry, scenario, run, method, metric;
  double baseline = 0.0;   ///< mean over the row's repetitions (NaN when NULL on every one)
  double contender = 0.0;  ///< the same on the contender side
  bool timing = false;     ///< a solve_ns metric: the U test applies
  std::string samples;     ///< "repetitions" or "samples": what the U test compared; "" none
  std::size_t n_baseline = 0, n_contender = 0;  ///< sizes of the U test's samples
  double p_value = 1.0;                         ///< U test, two-sided
  bool regression = false;   ///< significant (p < alpha) and slower by more than the threshold
  bool improvement = false;  ///< significant and faster by more than the threshold
};

/// A finished comparison.
struct Comparison {
  std::string baseline_name, contender_name;  ///< "DB experiment @ code version"
  std::vector<CompareRow> rows;
  std::vector<std::string> only_baseline;   ///< row labels found on one side only
  std::vector<std::string> only_contender;  ///< the same for the contender
  std::vector<std::string> versions;        ///< with list_versions: "VERSION  CELLS  NEWEST"
  int regressions = 0;                      ///< rows with `regression`
};

/// Reads both sides and compares them. Without a baseline code version, database or experiment
/// different from the contender's, the baseline is the newest other code version of the
/// contender's cells stored in its database. Throws InputError when a side has no cells or both
/// sides are the same cells.
[[nodiscard]] Comparison Compare(const CompareOptions& options);

/// Writes the comparison as an aligned table (`format` "table") or CSV ("csv", every digit).
void WriteComparison(const Comparison& comparison, const CompareOptions& options,
                     const std::string& format, std::ostream& out);

}  // namespace wb
