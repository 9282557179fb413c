/// \file
/// The iteration of the interior-point solver: residuals, predictor, corrector, step length
/// and the best iterate, as in CVXOPT `coneqp`.
#include <algorithm>
#include <cmath>
#include <limits>

#include "methods/optimization/detail/socp_kernels.hpp"
#include "methods/optimization/detail/socp_solver.hpp"

// The lane helpers take and return packs by value; they are always inlined, so the note that a
// 32-byte vector argument's ABI depends on AVX does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace wb::socp {

WB_LANES_MULTIVERSION void Solver::Residuals(double* pres, double* dres, double* gap, double* pcost,
                                             double* dcost) {
  const Pack zero = Splat(0.0);
  Pack yp[6], ry[6];
#pragma GCC unroll 16
  for (int r = 0; r < 6; ++r) {
    yp[r] = Splat(y_(r));
    ry[r] = zero;
  }
  Pack rx2 = zero, rz2 = zero, gp = zero, pc = zero, hz = zero;
  Cones gx{};  // zeroed: ConeProducts writes only the present slots
  for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
    for (int c = 0; c < 3; ++c) {
      ln.work.r_x.v[c] = ColumnTimes(ln.data.a, c, yp);
    }
#pragma GCC unroll 16
    for (int e = 0; e < 2; ++e) {
      ln.work.r_x.v[3 + e] = ln.data.cost_u[e];
      pc += ln.data.cost_u[e] * ln.iter.x.v[3 + e];
    }
#pragma GCC unroll 16
    for (int r = 0; r < 6; ++r) {
      ry[r] += RowTimes(ln.data.a, r, ln.iter.x.v);
    }
    AddConeTransposes(ln.data, ln.iter.z, &ln.work.r_x);
    ConeProducts(ln.data, ln.iter.x, &gx);
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.data.any[k]) continue;
      Pack* rz = ln.work.r_z.c[k];
#pragma GCC unroll 16
      for (int c = 0; c < 4; ++c) {
        rz[c] = gx.c[k][c] + ln.iter.s.c[k][c] - ln.data.h_cone[k][c];
        rz2 += rz[c] * rz[c];
      }
      gp += ln.data.present[k] * Dot4(ln.iter.s.c[k], ln.iter.z.c[k]);
      hz += ln.data.present[k] * Dot4(ln.data.h_cone[k], ln.iter.z.c[k]);
    }
    for (const Pack& r : ln.work.r_x.v) rx2 += r * r;
  }
  const Pack sums[3] = {lanes::Sum4(ry[0], ry[1], ry[2], ry[3]), lanes::Sum4(ry[4], ry[5], gp, pc),
                        lanes::Sum4(hz, rz2, rx2, zero)};
#pragma GCC unroll 16
  for (int r = 0; r < 6; ++r)
    r_y_(r) = (sums[r / 4][r % 4] - data_.b(r)) * (1.0 - data_.row_mask(r));
  *gap = sums[1][2];
  *pcost = sums[1][3];
  *dcost = -data_.b.dot(y_) - sums[2][0];
  *pres = std::max(r_y_.norm(), std::sqrt(sums[2][1])) / data_.h_norm;
  *dres = std::sqrt(sums[2][2]) / data_.c_norm;
}

WB_LANES_MULTIVERSION double Solver::SlackStepAndMaxStep(double cap) {
  Pack step = Splat(cap);
  for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.data.any[k]) continue;
      // ds from the linearised primal equation G dx + ds = −r_z (rather than from the
      // complementarity row) so that solve errors never accumulate in the primal residual.
      Pack* ds = ln.work.ds.c[k];
#pragma GCC unroll 16
      for (int c = 0; c < 4; ++c) ds[c] = -ln.work.r_z.c[k][c] - ln.work.gdx.c[k][c];
      step = SocMaxStepLanes(ln.iter.s.c[k], ln.factor.s_jnorm2[k], ds, step);
      step = SocMaxStepLanes(ln.iter.z.c[k], ln.factor.z_jnorm2[k], ln.work.dz.c[k], step);
    }
  }
  return lanes::Smallest(step);
}

namespace {
// True when the dual residual `dres` after a step of length `step` from an iterate with dual
// residual `last_dres` exceeds twice the exact (1 − step) contraction of the linearised dual
// equation, by more than a tenth of the tolerance: the unrefined solves' rounding error then
// accumulates in the dual iterate. It does so long before the gap is small when the optimal
// multipliers are large, e.g. nearly parallel applied forces whose balls (19) are all active
// with nearly parallel normals (multipliers of order 1/angle between them), where an
// unrefined run loses its dual residual and has to be repeated from the start.
bool DualResidualDrifted(double last_dres, double step, double dres,
                         const SocpIpmSettings& settings) {
  return dres > 2.0 * (1.0 - step) * last_dres + 0.1 * settings.feasibility_tolerance;
}
}  // namespace

[[gnu::always_inline]] inline double Solver::TrackBest(const SocpResult& res,
                                                       const SocpIpmSettings& settings,
                                                       BestIterate* best) {
  // Acceptable iterates (see SocpIpmSettings) rank before all others, then by the largest
  // ratio to the targets.
  const bool acceptable = res.primal_residual <= settings.acceptable_feasibility &&
                          res.dual_residual <= settings.acceptable_feasibility &&
                          res.duality_gap <= settings.acceptable_gap;
  const double merit = std::max({res.primal_residual / settings.feasibility_tolerance,
                                 res.dual_residual / settings.feasibility_tolerance,
                                 res.duality_gap / settings.gap_tolerance});
  if ((acceptable && !best->acceptable) ||
      (acceptable == best->acceptable && merit < best->merit)) {
    best->acceptable = acceptable;
    best->merit = merit;
    best->result = res;
    best->is_current = true;  // copied only when a step leaves it (see SaveBestIfLeaving)
  }
  return merit;
}

[[gnu::always_inline]] inline void Solver::SaveBestIfLeaving(BestIterate* best) {
  // Only an acceptable best iterate is ever restored (Finish), and only once a step has left
  // it: it is copied then, not at every improvement (a copy of x, s, z per iteration costs
  // 5–7 % of a solve at n = 100).
  if (!best->is_current) return;
  best->is_current = false;
  if (!best->acceptable) return;
  memory_.best_y = y_;
  for (Lanes& ln : lanes_) {
    ln.memory.best_x = ln.iter.x;
    ln.memory.best_s = ln.iter.s;
    ln.memory.best_z = ln.iter.z;
  }
}

[[gnu::always_inline]] inline SocpResult Solver::Finish(const SocpResult& res,
                                                        const SocpIpmSettings& settings,
                                                        BestIterate* best) {
  if (res.status == SocpStatus::kOptimal) return res;
  SocpResult& b = best->result;
  if (b.primal_residual <= settings.acceptable_feasibility &&
      b.dual_residual <= settings.acceptable_feasibility &&
      b.duality_gap <= settings.acceptable_gap) {
    if (!best->is_current) {
      y_ = memory_.best_y;
      for (Lanes& ln : lanes_) {
        ln.iter.x = ln.memory.best_x;
        ln.iter.s = ln.memory.best_s;
        ln.iter.z = ln.memory.best_z;
      }
    }
    b.iterations = res.iterations;
    b.status = SocpStatus::kOptimal;
    return b;
  }
  return res;
}

[[gnu::always_inline]] inline double Solver::Predictor(double gap, Vector6d* dy) {
  // Affine scaling: λ ∘ (W⁻¹ds + W dz) = −λ ∘ λ, i.e. W⁻¹ds + W dz = −λ. Leaves the affine
  // step's ds_a, dz_a for the corrector.
  for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
    for (int q = 0; q < kVars; ++q) ln.work.bx.v[q] = -ln.work.r_x.v[q];
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.data.any[k]) continue;
      Pack w_lambda[4];
      ApplyW(ln.factor.beta[k], ln.factor.v.c[k], ln.factor.lambda.c[k], w_lambda);
#pragma GCC unroll 16
      for (int c = 0; c < 4; ++c) {
        ln.work.bz.c[k][c] = (w_lambda[c] - ln.work.r_z.c[k][c]) * ln.data.present[k];
      }
    }
  }
  // The affine direction only sets the centring parameter: no refinement.
  SolveKkt(-r_y_, dy, 0);
  const double alpha = SlackStepAndMaxStep(1.0);
  Pack gap_aff = Splat(0.0);
  for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.data.any[k]) continue;
      Pack sa[4], za[4];
#pragma GCC unroll 16
      for (int c = 0; c < 4; ++c) {
        sa[c] = ln.iter.s.c[k][c] + alpha * ln.work.ds.c[k][c];
        za[c] = ln.iter.z.c[k][c] + alpha * ln.work.dz.c[k][c];
      }
      gap_aff += ln.data.present[k] * Dot4(sa, za);
      // W⁻¹ ds_a = −λ − W dz_a: the complementarity row of the affine system.
      ApplyW(ln.factor.beta[k], ln.factor.v.c[k], ln.work.dz.c[k], ln.work.dz_a.c[k]);
#pragma GCC unroll 16
      for (int c = 0; c < 4; ++c)
        ln.work.ds_a.c[k][c] = -ln.factor.lambda.c[k][c] - ln.work.dz_a.c[k][c];
    }
  }
  const double ratio = std::clamp(lanes::Sum(gap_aff) / gap, 0.0, 1.0);
  return ratio * ratio * ratio;  // Mehrotra's centring heuristic
}

[[gnu::always_inline]] inline void Solver::Corrector(double centring, int refinement_steps,
                                                     Vector6d* dy) {
  // λ ∘ (W⁻¹ds + W dz) = −λ ∘ λ − (W⁻¹ds_a) ∘ (W dz_a) + σ μ e, with centring = σ μ.
  const Pack centre = Splat(centring);
  for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.data.any[k]) continue;
      // λ ⋄ (−λ ∘ λ) = −λ, so only the second-order and centring terms need the solve:
      // rs = λ ⋄ target − λ with target = σ μ e − ds_a ∘ dz_a.
      const Pack* da = ln.work.ds_a.c[k];
      const Pack* za = ln.work.dz_a.c[k];
      const Pack* lm = ln.factor.lambda.c[k];
      Pack target[4];
      target[0] = centre - Dot4(da, za);
#pragma GCC unroll 16
      for (int c = 1; c < 4; ++c) target[c] = -(da[0] * za[c] + za[0] * da[c]);
      const Pack det = lm[0] * lm[0] - (lm[1] * lm[1] + lm[2] * lm[2] + lm[3] * lm[3]);
      Pack rs[4];
      const Pack u0 =
          (lm[0] * target[0] - (lm[1] * target[1] + lm[2] * target[2] + lm[3] * target[3])) / det;
      rs[0] = u0 - lm[0];
      const Pack inv_l0 = 1.0 / lm[0];  // one division for the three components
#pragma GCC unroll 16
      for (int c = 1; c < 4; ++c) rs[c] = (target[c] - u0 * lm[c]) * inv_l0 - lm[c];
      Pack w_rs[4];
      ApplyW(ln.factor.beta[k], ln.factor.v.c[k], rs, w_rs);
#pragma GCC unroll 16
      for (int c = 0; c < 4; ++c) {
        ln.work.bz.c[k][c] = (-ln.work.r_z.c[k][c] - w_rs[c]) * ln.data.present[k];
      }
    }
  }
  SolveKkt(-r_y_, dy, refinement_steps);
}

[[gnu::always_inline]] inline void Solver::TakeStep(double step, const Vector6d& dy) {
  y_ += step * dy;
  for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
    for (int q = 0; q < kVars; ++q) ln.iter.x.v[q] += step * ln.work.dx.v[q];
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.data.any[k]) continue;
#pragma GCC unroll 16
      for (int c = 0; c < 4; ++c) {
        ln.iter.s.c[k][c] += step * ln.work.ds.c[k][c];
        ln.iter.z.c[k][c] += step * ln.work.dz.c[k][c];
      }
    }
  }
}

WB_LANES_MULTIVERSION SocpResult Solver::Run(const SocpIpmSettings& settings, const RunMode& mode) {
  BestIterate best;
  best.result.status = SocpStatus::kNumericalError;
  best.result.primal_residual = best.result.dual_residual = best.result.duality_gap =
      std::numeric_limits<double>::infinity();
  best.merit = std::numeric_limits<double>::infinity();
  SocpResult res;
  // Refinement of the corrector solve: always with `refine_always`, from the first iteration
  // whose dual residual did not contract with the step (see DualResidualDrifted) and once the
  // gap is small.
  bool refine_all = mode.refine_always;
  first_step_short_ = false;
  double last_dres = 0.0, last_step = 0.0;
  for (int it = 0;; ++it) {
    double pres, dres, gap, pcost, dcost;
    Residuals(&pres, &dres, &gap, &pcost, &dcost);
    if (it > 0 && DualResidualDrifted(last_dres, last_step, dres, settings)) refine_all = true;
    last_dres = dres;
    res.iterations = it;
    res.primal_residual = pres;
    res.dual_residual = dres;
    res.duality_gap = std::max(gap, std::abs(pcost - dcost)) / std::max(1.0, std::abs(pcost));
    res.cost = pcost;
    if (!std::isfinite(pres) || !std::isfinite(dres) || !std::isfinite(res.duality_gap)) {
      res.status = SocpStatus::kNumericalError;
      return Finish(res, settings, &best);
    }
    if (pres <= settings.feasibility_tolerance && dres <= settings.feasibility_tolerance &&
        res.duality_gap <= settings.gap_tolerance) {
      res.status = SocpStatus::kOptimal;
      return res;
    }
    const double merit = TrackBest(res, settings, &best);
    // Round-off floor: once an acceptable iterate exists, a step that does not improve on it
    // means the directions are dominated by rounding error (the KKT system grows
    // ill-conditioned as s ∘ z → 0); further steps only degrade the iterate.
    if ((best.acceptable && merit > best.merit) || it >= settings.max_iterations) {
      res.status = SocpStatus::kMaxIterations;
      return Finish(res, settings, &best);
    }
    if (!ComputeScaling() || !Factor()) {
      res.status = SocpStatus::kNumericalError;
      return Finish(res, settings, &best);
    }
    const double mu = gap / data_.degree;
    Vector6d dy;
    const double sigma = Predictor(gap, &dy);
    // Rounding error in the direction matters near the optimum, where the scaled KKT system
    // grows ill-conditioned, and wherever it has made the dual residual drift; elsewhere the
    // next iteration absorbs it.
    const bool refine = refine_all || res.duality_gap < 1e-6;
    // Once the dual residual has drifted, the unrefined error of the direction dominates
    // it: refine until converged (at most drift_refinement_steps passes).
    const int passes = refine_all
                           ? std::max(settings.refinement_steps, settings.drift_refinement_steps)
                           : settings.refinement_steps;
    Corrector(sigma * mu, refine ? passes : 0, &dy);
    // Step length: 0.99 of the way to the boundary of the cones, at most a full step; with
    // cautious steps, 0.95 after a short step, up to 0.99 after a full one.
    const double fraction =
        mode.cautious_steps && it > 0 ? 0.95 + 0.04 * std::min(1.0, last_step / 0.99) : 0.99;
    double step = SlackStepAndMaxStep(1.0 / fraction);
    step *= fraction;
    if (!(step > 1e-14)) {
      res.status = SocpStatus::kNumericalError;
      return Finish(res, settings, &best);
    }
    if (it == 0 && step < mode.first_step_floor) {
      first_step_short_ = true;
      res.iterations = 1;
      res.status = SocpStatus::kMaxIterations;
      return res;
    }
    last_step = step;
    SaveBestIfLeaving(&best);
    TakeStep(step, dy);
  }
}

}  // namespace wb::socp
