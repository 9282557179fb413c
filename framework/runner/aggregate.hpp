#pragma once
/// \file
/// Per-cell aggregation of the per-sample measures: means and maxima of F_I, T_I, γ,
/// errors against the ground truth (RMSE, max), false disagreement, inflation, plausibility,
/// solve times (median, p95, max), iterations and failure counts, and the samples a fallback
/// solver answered (counted, and timed apart from the others). The metric names are the
/// `metric` column of the `summary` view and are listed in results/README.md.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "framework/core/decomposition.hpp"
#include "framework/core/measures.hpp"
#include "framework/experiment/experiment.hpp"
#include "framework/experiment/metrics.hpp"
#include "framework/scene.hpp"

namespace wb {

/// The applied wrench scale of one sample: ½Σ‖f_i‖ and ½Σ‖r_i × f_i + t_i‖, i.e. F_I and T_I of
/// [Donner2018 eq. 28] when the whole applied wrench is taken as internal.
std::pair<double, double> AppliedScale(const Problem& p);

/// Tolerances of "F_I ≈ 0" and "T_I ≈ 0" for one sample: abs + rel · ½Σ‖f_i‖ and
/// abs + rel · ½Σ‖r_i × f_i + t_i‖ (the largest F_I / T_I any decomposition can report).
std::pair<double, double> DisagreementTolerances(const Problem& p, const MeasureSpec& spec);

/// Accumulates a scene's reference (Sample::F_I_reference, T_I_reference) and a method's
/// deviation from it. Kept apart from the truth: a reference equals some contender's formula,
/// so no truth-based metric (errors, inflation, false disagreement) ever reads it.
struct ReferenceAccumulator {
  /// One measure (F_I or T_I).
  class Measure {
   public:
    /// Adds a reference value; NaN (no reference) is skipped.
    void AddValue(double reference);
    /// Adds a method's value against the reference; skipped where the reference is NaN.
    void AddError(double reference, double method);
    /// Mean of the reference values, NaN if none.
    double Mean() const;
    /// Largest reference value, NaN if none.
    double Max() const;
    /// Root mean square of (method − reference), NaN if none.
    double Rmse() const;

   private:
    double sum_ = 0.0, max_ = 0.0, sq_err_ = 0.0;
    std::int64_t count_ = 0, err_count_ = 0;
  };
  /// Adds one sample's reference (every sample, whatever the method's status).
  void AddReference(double F_ref, double T_ref);
  /// Adds the method's F_I, T_I of an ok sample.
  void AddMethod(double F_ref, double T_ref, double F_I, double T_I);

  Measure F;  ///< F_I
  Measure T;  ///< T_I
};

/// Accumulates one cell's samples; memory is O(samples) only for the solve times.
class CellAccumulator {
 public:
  /// Uses `spec` for the false-disagreement tolerances.
  explicit CellAccumulator(const MeasureSpec& spec) : spec_(spec) {}

  /// Adds one sample: `d` is the method's result, `m` its measures (read only when d is ok).
  void Add(const Sample& sample, const Decomposition& d, const SampleMeasures& m,
           std::int64_t solve_ns);

  /// Adds the time of a one-time setup (Method::Prepare and sizing the result for a new n,
  /// e.g. before the first sample), reported as `solve_ns_setup` and kept out of solve_ns_*.
  void AddSetup(std::int64_t setup_ns) { setup_ns_ += setup_ns; }

  /// The metrics, named as AggregateMetricNames(); NaN where undefined (stored as NULL).
  std::vector<std::pair<std::string, double>> Finish() const;

  /// Samples added.
  std::int64_t samples() const { return samples_; }
  /// Samples with status failed.
  std::int64_t failed() const { return failed_; }

 private:
  // The iteration counts of an ok sample its own solver answered (not a fallback).
  void AddIterations(const Decomposition& d);

  MeasureSpec spec_;
  std::int64_t samples_ = 0, ok_ = 0, failed_ = 0, not_applicable_ = 0;
  double F_sum_ = 0, T_sum_ = 0, F_max_ = 0, T_max_ = 0;
  double F_null_sum_ = 0, T_null_sum_ = 0, F_null_max_ = 0, T_null_max_ = 0;  // of h − h_M
  double gamma_sum_ = 0;
  std::int64_t gamma_count_ = 0;
  double cost_sum_ = 0;
  // Truth over every sample that has it (method-independent).
  double F_truth_sum_ = 0, T_truth_sum_ = 0, F_truth_max_ = 0, T_truth_max_ = 0;
  std::int64_t F_truth_count_ = 0, T_truth_count_ = 0;
  // Largest applied scale (AppliedScale) over every sample (method-independent).
  double applied_F_max_ = 0, applied_T_max_ = 0;
  // Means of F_I/T_I over the ok samples that have a truth (for inflation).
  double F_sum_with_truth_ = 0, T_sum_with_truth_ = 0, F_truth_sum_ok_ = 0, T_truth_sum_ok_ = 0;
  double F_sq_err_ = 0, T_sq_err_ = 0, F_err_max_ = 0, T_err_max_ = 0;
  std::int64_t F_err_count_ = 0, T_err_count_ = 0;
  std::int64_t truth_zero_ = 0, false_disagreement_ = 0;
  double plaus_max_ = 0, plaus_sum_ = 0;
  double iterations_sum_ = 0;
  int iterations_max_ = 0;
  // The same split by Decomposition::warm_started (fallback samples excluded).
  std::int64_t cold_count_ = 0, warm_count_ = 0;
  int cold_iterations_max_ = 0, warm_iterations_max_ = 0;
  double warm_iterations_sum_ = 0;
  std::vector<std::int64_t> solve_ns_;
  ReferenceAccumulator reference_;
  // Ok samples answered by a fallback solver (Decomposition::fallback): their solve times.
  std::vector<std::int64_t> fallback_solve_ns_;
  std::int64_t setup_ns_ = 0;  // one-time setups (AddSetup)
};

}  // namespace wb
