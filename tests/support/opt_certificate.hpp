#pragma once
/// \file
/// An independent check of answers to Donner2018 eq. 17–21 (`opt`): recomputes, from the
/// problem and h_M alone, the grasp equalities (18), the balls (19)–(21) and a lower bound on
/// the optimal cost by Lagrangian duality, so that an answer is judged by numbers the solver did
/// not compute. Nothing here reads the solver's certificate fields or settings.
///
/// Lower bound. For any multipliers λ = (λ_F, λ_T) of (18) and any vectors μ_k of the balls
/// ‖M_k x − c_k‖ ≤ ρ_k, every feasible x satisfies μ_kᵀ(M_k x − c_k) − ‖μ_k‖ ρ_k ≤ 0, so
///   J(x) ≥ L(x) = J(x) − λᵀ(G h_M − G h) + Σ_k μ_kᵀ(M_k x − c_k) − ‖μ_k‖ ρ_k,
/// and J* ≥ min of L over any superset of the feasible set (weak duality). The superset used is
/// ‖f_M,i‖ ≤ ‖f_i‖, ‖t_M,i‖ ≤ ‖t_i‖ (each ball (19), (21) has diameter ‖x_i‖ and contains 0),
/// on which L separates per effector into min_{‖y‖ ≤ R} α‖y‖ + pᵀy = R min(0, α − ‖p‖); for
/// s = 1 the term w‖S(r_i) f_M,i‖ is bounded below by w ξᵀ S(r_i) f_M,i with ‖ξ‖ ≤ 1. The bound
/// is valid for every choice of λ, μ, ξ; only its tightness depends on them. They are
/// reconstructed from h_M by least squares on the stationarity conditions of eq. 17–21 (active
/// balls get a multiple of their outward normal, components of h_M that vanish get the
/// multipliers that best satisfy their subgradient condition), so a wrong h_M gives a bound far
/// below J(h_M) and the check fails.

#include <gtest/gtest.h>

#include "framework/core/decomposition.hpp"
#include "framework/core/problem.hpp"

namespace wb::testing {

/// Quantities recomputed from (p, h_M) for one answer to Donner2018 eq. 17–21.
struct OptRecheck {
  /// Largest |G h_M − G h| row, relative to the sum of magnitudes that row adds (force rows:
  /// Σ ‖f_i‖ + ‖f_M,i‖; torque rows: Σ ‖r_i‖(‖f_i‖ + ‖f_M,i‖) + ‖t_i‖ + ‖t_M,i‖) [eq. 18].
  double equality = 0.0;
  /// Largest distance of h_M outside a ball (19)–(21), relative to σ (largest applied norm).
  double ball = 0.0;
  /// J(h_M) of eq. 17, evaluated here.
  double cost = 0.0;
  /// Lower bound on the optimal cost J* (see the file comment).
  double lower_bound = 0.0;
  /// (J(h_M) − lower bound) / max(J(h_M), σ): the relative suboptimality h_M is proven to have
  /// at most (negative when h_M is infeasible enough to undercut J*).
  double gap = 0.0;
};

/// Recomputes equality residual, ball violation, cost and the lower bound for h_M (6 × n) as
/// an answer to eq. 17–21 with weights s ∈ {0, 1}, w ∈ [0, 1) on problem p.
OptRecheck RecheckOptAnswer(const Problem& p, const Wrenches& h_M, int s, double w);

/// Tolerance of the re-check, relative (see OptRecheck's fields), derived from double precision
/// and not from any solver setting. An interior-point method in double precision cannot place
/// its answer closer than ~√ε ≈ 1.5e-8 σ (ε = 2.2e-16) to the optimum where strict
/// complementarity fails (an active ball whose multiplier vanishes: the distance to the optimum
/// is the square root of the attainable gap). The bound then inherits the error of multipliers
/// reconstructed from the directions x̂ of the answer's components, √ε σ / ‖x‖, weighted by ‖x‖
/// in the least squares: components of a few % of σ, common in the test families, give
/// ~√ε / 0.03 ≈ 5e-7 in the worst case. 1e-6 still rejects any answer that is wrong by a
/// visible amount (a wrong active set moves h_M and J by O(σ)). Feasibility ((18)–(21)) is held
/// to the same number, though a correct ipm answer meets it to ~1e-16.
inline constexpr double kOptRecheckTolerance = 1e-6;

/// Checks an ok decomposition as an answer to eq. 17–21 with weights (s, w): equality, balls,
/// and proven suboptimality (gap) each within `tol`, and h_I = h − h_M. Fails on a non-ok
/// status.
::testing::AssertionResult PassesOptRecheck(const Problem& p, const Decomposition& d, int s,
                                            double w, double tol = kOptRecheckTolerance);

}  // namespace wb::testing
