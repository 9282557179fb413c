#include "framework/runner/aggregate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace wb {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Ratio(double num, double den) { return den > 0.0 ? num / den : kNaN; }

/// Nearest-rank percentile of sorted values.
double Percentile(const std::vector<std::int64_t>& sorted, double q) {
  if (sorted.empty()) return kNaN;
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  return static_cast<double>(sorted[std::min(sorted.size() - 1, rank == 0 ? 0 : rank - 1)]);
}

}  // namespace

void ReferenceAccumulator::Measure::AddValue(double reference) {
  if (!std::isfinite(reference)) return;
  sum_ += reference;
  max_ = std::max(max_, reference);
  ++count_;
}

void ReferenceAccumulator::Measure::AddError(double reference, double method) {
  if (!std::isfinite(reference)) return;
  const double e = method - reference;
  sq_err_ += e * e;
  ++err_count_;
}

double ReferenceAccumulator::Measure::Mean() const {
  return Ratio(sum_, static_cast<double>(count_));
}

double ReferenceAccumulator::Measure::Max() const { return count_ > 0 ? max_ : kNaN; }

double ReferenceAccumulator::Measure::Rmse() const {
  return std::sqrt(Ratio(sq_err_, static_cast<double>(err_count_)));
}

void ReferenceAccumulator::AddReference(double F_ref, double T_ref) {
  F.AddValue(F_ref);
  T.AddValue(T_ref);
}

void ReferenceAccumulator::AddMethod(double F_ref, double T_ref, double F_I, double T_I) {
  F.AddError(F_ref, F_I);
  T.AddError(T_ref, T_I);
}

std::pair<double, double> AppliedScale(const Problem& p) {
  double f_scale = 0.0;
  double t_scale = 0.0;
  for (Eigen::Index i = 0; i < p.n(); ++i) {
    const Vector3d f = p.h.col(i).head<3>();
    f_scale += f.norm();
    t_scale += (p.r.col(i).cross(f) + p.h.col(i).tail<3>()).norm();
  }
  return {0.5 * f_scale, 0.5 * t_scale};
}

std::pair<double, double> DisagreementTolerances(const Problem& p, const MeasureSpec& spec) {
  const auto [f_scale, t_scale] = AppliedScale(p);
  return {spec.tolerance_abs_N + spec.tolerance_rel * f_scale,
          spec.tolerance_abs_Nm + spec.tolerance_rel * t_scale};
}

void CellAccumulator::Add(const Sample& sample, const Decomposition& d, const SampleMeasures& m,
                          std::int64_t solve_ns) {
  ++samples_;
  const auto [f_scale, t_scale] = AppliedScale(sample.problem);
  applied_F_max_ = std::max(applied_F_max_, f_scale);
  applied_T_max_ = std::max(applied_T_max_, t_scale);
  const bool has_F_truth = std::isfinite(sample.F_I_truth);
  const bool has_T_truth = std::isfinite(sample.T_I_truth);
  if (has_F_truth) {
    F_truth_sum_ += sample.F_I_truth;
    F_truth_max_ = std::max(F_truth_max_, sample.F_I_truth);
    ++F_truth_count_;
  }
  if (has_T_truth) {
    T_truth_sum_ += sample.T_I_truth;
    T_truth_max_ = std::max(T_truth_max_, sample.T_I_truth);
    ++T_truth_count_;
  }
  reference_.AddReference(sample.F_I_reference, sample.T_I_reference);
  if (d.status == Status::kFailed) {
    ++failed_;
    return;
  }
  if (d.status == Status::kNotApplicable) {
    ++not_applicable_;
    return;
  }
  ++ok_;
  F_sum_ += m.F_I;
  T_sum_ += m.T_I;
  F_max_ = std::max(F_max_, m.F_I);
  T_max_ = std::max(T_max_, m.T_I);
  F_null_sum_ += m.F_I_nullspace;
  T_null_sum_ += m.T_I_nullspace;
  F_null_max_ = std::max(F_null_max_, m.F_I_nullspace);
  T_null_max_ = std::max(T_null_max_, m.T_I_nullspace);
  if (std::isfinite(m.gamma)) {
    gamma_sum_ += m.gamma;
    ++gamma_count_;
  }
  cost_sum_ += m.cost_manipulation;
  plaus_max_ = std::max(plaus_max_, m.plausibility_violation);
  plaus_sum_ += m.plausibility_violation;
  // A fallback solver's time and iterations are not the method's: kept apart so that
  // solve_ns_* time one solver and iterations_* count one solver's iterations.
  (d.fallback ? fallback_solve_ns_ : solve_ns_).push_back(solve_ns);
  if (!d.fallback) AddIterations(d);

  if (has_F_truth) {
    const double e = m.F_I - sample.F_I_truth;
    F_sq_err_ += e * e;
    F_err_max_ = std::max(F_err_max_, std::abs(e));
    ++F_err_count_;
    F_sum_with_truth_ += m.F_I;
    F_truth_sum_ok_ += sample.F_I_truth;
  }
  if (has_T_truth) {
    const double e = m.T_I - sample.T_I_truth;
    T_sq_err_ += e * e;
    T_err_max_ = std::max(T_err_max_, std::abs(e));
    ++T_err_count_;
    T_sum_with_truth_ += m.T_I;
    T_truth_sum_ok_ += sample.T_I_truth;
  }
  reference_.AddMethod(sample.F_I_reference, sample.T_I_reference, m.F_I, m.T_I);
  if (has_F_truth || has_T_truth) {
    // False disagreement: the truth is zero, the method reports disagreement.
    const auto [tol_F, tol_T] = DisagreementTolerances(sample.problem, spec_);
    const bool zero_F = has_F_truth && sample.F_I_truth <= tol_F;
    const bool zero_T = has_T_truth && sample.T_I_truth <= tol_T;
    if (zero_F || zero_T) {
      ++truth_zero_;
      if ((zero_F && m.F_I > tol_F) || (zero_T && m.T_I > tol_T)) ++false_disagreement_;
    }
  }
}

void CellAccumulator::AddIterations(const Decomposition& d) {
  iterations_sum_ += d.iterations;
  iterations_max_ = std::max(iterations_max_, d.iterations);
  // Cold and warm-started solves take different numbers of iterations: kept apart too.
  if (d.warm_started) {
    warm_iterations_sum_ += d.iterations;
    ++warm_count_;
    warm_iterations_max_ = std::max(warm_iterations_max_, d.iterations);
  } else {
    ++cold_count_;
    cold_iterations_max_ = std::max(cold_iterations_max_, d.iterations);
  }
}

std::vector<std::pair<std::string, double>> CellAccumulator::Finish() const {
  std::vector<std::int64_t> sorted = solve_ns_;
  std::sort(sorted.begin(), sorted.end());
  double solve_sum = 0.0;
  for (auto v : sorted) solve_sum += static_cast<double>(v);
  std::vector<std::int64_t> fallback_sorted = fallback_solve_ns_;
  std::sort(fallback_sorted.begin(), fallback_sorted.end());
  const double ok = static_cast<double>(ok_);
  const double ok_or_nan = ok_ > 0 ? ok : kNaN;
  std::vector<std::pair<std::string, double>> out = {
      {"samples", static_cast<double>(samples_)},
      {"failures", static_cast<double>(failed_)},
      {"not_applicable", static_cast<double>(not_applicable_)},
      {"F_I_mean", F_sum_ / ok_or_nan},
      {"F_I_max", ok_ > 0 ? F_max_ : kNaN},
      {"T_I_mean", T_sum_ / ok_or_nan},
      {"T_I_max", ok_ > 0 ? T_max_ : kNaN},
      // eq. 28 of h − h_M; differs from F_I/T_I only for methods with their own disagreement.
      {"F_I_nullspace_mean", F_null_sum_ / ok_or_nan},
      {"F_I_nullspace_max", ok_ > 0 ? F_null_max_ : kNaN},
      {"T_I_nullspace_mean", T_null_sum_ / ok_or_nan},
      {"T_I_nullspace_max", ok_ > 0 ? T_null_max_ : kNaN},
      {"gamma_mean", Ratio(gamma_sum_, static_cast<double>(gamma_count_))},
      {"cost_mean", cost_sum_ / ok_or_nan},
      {"F_I_truth_mean", Ratio(F_truth_sum_, static_cast<double>(F_truth_count_))},
      {"F_I_truth_max", F_truth_count_ > 0 ? F_truth_max_ : kNaN},
      {"T_I_truth_mean", Ratio(T_truth_sum_, static_cast<double>(T_truth_count_))},
      {"T_I_truth_max", T_truth_count_ > 0 ? T_truth_max_ : kNaN},
      {"applied_F_max", samples_ > 0 ? applied_F_max_ : kNaN},
      {"applied_T_max", samples_ > 0 ? applied_T_max_ : kNaN},
      {"F_I_rmse", std::sqrt(Ratio(F_sq_err_, static_cast<double>(F_err_count_)))},
      {"T_I_rmse", std::sqrt(Ratio(T_sq_err_, static_cast<double>(T_err_count_)))},
      {"F_I_error_max", F_err_count_ > 0 ? F_err_max_ : kNaN},
      {"T_I_error_max", T_err_count_ > 0 ? T_err_max_ : kNaN},
      // Inflation: mean F_I / mean truth over the same samples; undefined when the truth is 0.
      {"F_I_inflation", F_truth_sum_ok_ > spec_.tolerance_abs_N * static_cast<double>(F_err_count_)
                            ? F_sum_with_truth_ / F_truth_sum_ok_
                            : kNaN},
      {"T_I_inflation", T_truth_sum_ok_ > spec_.tolerance_abs_Nm * static_cast<double>(T_err_count_)
                            ? T_sum_with_truth_ / T_truth_sum_ok_
                            : kNaN},
      {"false_disagreement_rate",
       Ratio(static_cast<double>(false_disagreement_), static_cast<double>(truth_zero_))},
      {"F_I_reference_mean", reference_.F.Mean()},
      {"F_I_reference_max", reference_.F.Max()},
      {"T_I_reference_mean", reference_.T.Mean()},
      {"T_I_reference_max", reference_.T.Max()},
      {"F_I_reference_rmse", reference_.F.Rmse()},
      {"T_I_reference_rmse", reference_.T.Rmse()},
      {"plausibility_violation_max", ok_ > 0 ? plaus_max_ : kNaN},
      {"plausibility_violation_mean", plaus_sum_ / ok_or_nan},
      {"solve_ns_median", Percentile(sorted, 0.5)},
      {"solve_ns_p95", Percentile(sorted, 0.95)},
      {"solve_ns_max", sorted.empty() ? kNaN : static_cast<double>(sorted.back())},
      {"solve_ns_mean", sorted.empty() ? kNaN : solve_sum / static_cast<double>(sorted.size())},
      {"fallbacks", static_cast<double>(fallback_sorted.size())},
      {"solve_ns_fallback_median", Percentile(fallback_sorted, 0.5)},
      {"solve_ns_fallback_max",
       fallback_sorted.empty() ? kNaN : static_cast<double>(fallback_sorted.back())},
      {"solve_ns_setup", static_cast<double>(setup_ns_)},
      {"iterations_mean",
       sorted.empty() ? kNaN : iterations_sum_ / static_cast<double>(sorted.size())},
      {"iterations_max", sorted.empty() ? kNaN : static_cast<double>(iterations_max_)},
      {"iterations_cold_max", cold_count_ > 0 ? static_cast<double>(cold_iterations_max_) : kNaN},
      {"iterations_warm_mean", Ratio(warm_iterations_sum_, static_cast<double>(warm_count_))},
      {"iterations_warm_max", warm_count_ > 0 ? static_cast<double>(warm_iterations_max_) : kNaN},
  };
  return out;
}

}  // namespace wb
