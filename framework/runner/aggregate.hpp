#pragma once
/// \file
/// Per-cell aggregation of the per-sample measures (SPEC §3): means and maxima of F_I, T_I, γ,
/// errors against the ground truth (RMSE, max), false disagreement, inflation, plausibility,
/// solve times (median, p95, max), iterations and failure counts, and the samples a fallback
/// solver answered (counted, and timed apart from the others). The metric names are the
/// `metric` column of the `summary` view (SPEC §6) and are listed in results/README.md.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "framework/core/decomposition.hpp"
#include "framework/core/measures.hpp"
#include "framework/experiment/experiment.hpp"
#include "framework/scene.hpp"

namespace wb {

/// Every metric a cell stores, in presentation order.
const std::vector<std::string>& AggregateMetricNames();

/// Tolerances of "F_I ≈ 0" and "T_I ≈ 0" for one sample: abs + rel · ½Σ‖f_i‖ and
/// abs + rel · ½Σ‖r_i × f_i + t_i‖ (the largest F_I / T_I any decomposition can report).
std::pair<double, double> DisagreementTolerances(const Problem& p, const MeasureSpec& spec);

/// Accumulates one cell's samples; memory is O(samples) only for the solve times.
class CellAccumulator {
 public:
  /// Uses `spec` for the false-disagreement tolerances.
  explicit CellAccumulator(const MeasureSpec& spec) : spec_(spec) {}

  /// Adds one sample: `d` is the method's result, `m` its measures (read only when d is ok).
  void Add(const Sample& sample, const Decomposition& d, const SampleMeasures& m,
           std::int64_t solve_ns);

  /// The metrics, named as AggregateMetricNames(); NaN where undefined (stored as NULL).
  std::vector<std::pair<std::string, double>> Finish() const;

  /// Samples added.
  std::int64_t samples() const { return samples_; }
  /// Samples with status failed.
  std::int64_t failed() const { return failed_; }

 private:
  MeasureSpec spec_;
  std::int64_t samples_ = 0, ok_ = 0, failed_ = 0, not_applicable_ = 0;
  double F_sum_ = 0, T_sum_ = 0, F_max_ = 0, T_max_ = 0;
  double gamma_sum_ = 0;
  std::int64_t gamma_count_ = 0;
  double cost_sum_ = 0;
  // Truth over every sample that has it (method-independent).
  double F_truth_sum_ = 0, T_truth_sum_ = 0, F_truth_max_ = 0, T_truth_max_ = 0;
  std::int64_t F_truth_count_ = 0, T_truth_count_ = 0;
  // Means of F_I/T_I over the ok samples that have a truth (for inflation).
  double F_sum_with_truth_ = 0, T_sum_with_truth_ = 0, F_truth_sum_ok_ = 0, T_truth_sum_ok_ = 0;
  double F_sq_err_ = 0, T_sq_err_ = 0, F_err_max_ = 0, T_err_max_ = 0;
  std::int64_t F_err_count_ = 0, T_err_count_ = 0;
  std::int64_t truth_zero_ = 0, false_disagreement_ = 0;
  double plaus_max_ = 0, plaus_sum_ = 0;
  double iterations_sum_ = 0;
  int iterations_max_ = 0;
  std::vector<std::int64_t> solve_ns_;
  // Ok samples answered by a fallback solver (Decomposition::fallback): their solve times.
  std::vector<std::int64_t> fallback_solve_ns_;
};

}  // namespace wb
