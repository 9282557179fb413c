#pragma once
/// \file
/// A primal-dual interior-point solver for exactly the second-order cone program of Donner2018
/// eq. 17–21, written for its structure.
///
/// Conic form (scaled so that the largest applied norm is 1). Per effector i the variables are
/// a force block v_f = (z_f, u_1, u_2) ∈ R⁵ with f_M,i = B_f z_f, and a torque block
/// v_t = (t_M,i, u_3) ∈ R⁴. B_f is I, [r̂ 0 0] (when S(r_i) f_i = 0 but f_i ≠ 0, so (20) is the
/// equality S(r_i) f_M,i = 0) or 0 (f_i = 0: (19) is the equality f_M,i = 0). Likewise t_M,i is
/// fixed to 0 when t_i = 0. Zero-radius balls are therefore equalities eliminated by the
/// parametrisation, never degenerate cones. The cones of effector i are
///   K1: (u_1, f_M,i) ∈ Q⁴,  K2: (u_2, S(r̂_i) f_M,i) ∈ Q⁴,  K3: (u_3, t_M,i) ∈ Q⁴  (epigraphs),
///   B1: (‖f_i‖/2, f_i/2 − f_M,i) ∈ Q⁴                     [Donner2018 eq. 19]
///   B2: (‖S(r̂_i)f_i‖/2, S(r̂_i)f_i/2 − S(r̂_i)f_M,i) ∈ Q⁴   [Donner2018 eq. 20, divided by ‖r_i‖]
///   B3: (‖t_i‖/2, t_i/2 − t_M,i) ∈ Q⁴                     [Donner2018 eq. 21]
/// (x_Mᵀx_M ≤ xᵀx_M is ‖x_M − x/2‖ ≤ ‖x‖/2), the cost is
///   (1−w) u_1 + s w ‖r_i‖ u_2 + w u_3                     [Donner2018 eq. 17]
/// and the only coupling is the six grasp equalities G h_M = G h [Donner2018 eq. 18], which are
/// replaced once per problem by an equivalent set with orthonormal rows (rank-revealing QR and
/// SVD of the 6 × 6 factor), dropping directions that G does not constrain.
///
/// Algorithm: infeasible-start primal-dual path following in the form of Vandenberghe's CVXOPT
/// `coneqp` (linear cost) — Nesterov–Todd scaling, Mehrotra predictor–corrector, least-squares
/// cold start. Each Newton step eliminates ds and dz per cone and each epigraph variable u_k
/// (a scalar coupled to one 3-vector), solves two 3 × 3 Cholesky systems per effector (force
/// and torque) and one 6 × 6 Schur system for the grasp multipliers: O(n) per iteration. Near
/// the optimum, and from the first iteration whose dual residual did not contract with its step,
/// the corrector's solve is followed by iterative refinement of the dual and
/// equality rows of the unreduced KKT system, the rows whose errors accumulate in the residuals
/// (ds comes from the primal equation; the z rows hold by construction, and their computed
/// residual would be rounding noise); the affine predictor only sets the centring parameter and
/// is never refined. A cold run that fails is repeated once with refinement in every
/// iteration. A run stops at the tolerances, or — once an iterate meets the acceptable levels —
/// at the first step that does not improve on the best iterate (the round-off floor). All
/// storage is sized by `Prepare(n)`; `Solve` does not allocate.
///
/// Layout: the iteration works on packs of four blocks (an effector's force or torque block)
/// stored as structures of arrays, one packed instruction per operation for all of them; the
/// packed kernels are built for the x86-64 baseline, x86-64-v3 and x86-64-v4 and selected by
/// the CPU's features when the program loads (methods/optimization/detail/, not installed).

#include <memory>

#include "framework/core/measures.hpp"
#include "framework/core/types.hpp"

namespace wb {

namespace socp {
class Solver;
}  // namespace socp

/// Settings of the interior-point solver.
struct SocpIpmSettings {
  CostWeights cost;                      ///< s and w of the cost [Donner2018 eq. 17]
  int max_iterations = 60;               ///< iteration limit of one (cold or warm) run
  double feasibility_tolerance = 1e-10;  ///< relative primal and dual residual at exit
  double gap_tolerance = 1e-13;          ///< relative duality gap at exit
  int refinement_steps = 2;  ///< refinement passes of the corrector solve (stop at 1e-13 rel.)
  /// Refinement passes of the corrector solve once the dual residual has drifted (it grew
  /// beyond the contraction of the step, see Run), and in every iteration of the cold run
  /// that refines always. Nearly parallel applied forces (all balls (19) active with
  /// multipliers of 1e4–1e5) need 3–6 passes there for the dual residual to follow the gap;
  /// with 2 the dual residual stalled above 1e-8 on 57 of 2000 cooperative_arms g3 samples.
  int drift_refinement_steps = 6;
  double warm_blend = 0.0;  ///< weight of the cold start point in a warm start (0: previous only)
  /// Least complementarity margin τ (scaled units) of a warm start: s moves τ / max(1, z₀) and
  /// z moves τ / max(1, s₀) into each cone; τ grows with the relative change of the data since
  /// the previous solution.
  double warm_margin = 1e-5;
  /// Depth per unit relative change of the applied wrenches (max_i ‖Δh_i‖ / σ).
  double warm_margin_per_change = 0.1;
  /// A warm run refines its corrector from its first iteration (drift_refinement_steps
  /// passes) when a multiplier z₀ of the previous solution exceeds this. An unrefined solve's
  /// rounding error in the dual residual grows with the multipliers, and a warm run, which
  /// starts close to the optimum, drifts before it can detect it (nearly parallel applied
  /// forces: multipliers of 1e4–1e6 in cooperative_arms g2/g3 and the beam squeeze). Such a
  /// run also probes its first step (warm_probe_step) and steps 0.95–0.99 of the way to the
  /// cones' boundary instead of 0.99.
  double warm_refine_multiplier = 1e2;
  /// A warm run from a solution with a multiplier above warm_refine_multiplier whose first step
  /// is shorter than this fraction of the Newton step started off the central path: the data
  /// change pushed a slack out of its cone by more than its margin τ / z₀, which is tiny when
  /// the multiplier z₀ is large, and the run would creep along the boundary. It is restarted
  /// once from the previous solution with a deeper margin (see warm_retry_margin_max); 0 turns
  /// this off.
  double warm_probe_step = 0.5;
  /// The restart's margin: 100 τ, or three times the largest product ε_k max(1, z_k,0) over the
  /// cones k whose slack the data change pushed a distance ε_k out of the cone (the margin
  /// that centres that pair), whichever is larger, but at most this (a cold start's μ is ≈ 1).
  double warm_retry_margin_max = 3e-2;
  /// When progress stalls (round-off) before the tolerances are met, the best iterate is
  /// accepted if its residuals and gap are within these. The gap target is far below them
  /// because at a non-strictly complementary optimum (an active ball whose multiplier is zero,
  /// e.g. [Erhart2015 eq. 24] plus a squeeze) the distance to the optimum is O(√gap).
  double acceptable_feasibility = 1e-8;
  double acceptable_gap = 1e-8;
};

/// Outcome of one solve.
enum class SocpStatus {
  kOptimal,         ///< residuals and duality gap below the tolerances
  kMaxIterations,   ///< iteration limit reached without meeting the tolerances
  kNumericalError,  ///< factorisation or step failure
};

/// Certificate of one solve, in the scaled units of the solver (largest applied norm = 1).
struct SocpResult {
  SocpStatus status = SocpStatus::kNumericalError;
  int iterations = 0;            ///< total interior-point iterations (warm + cold restart)
  double primal_residual = 0.0;  ///< max(‖Ax − b‖, ‖Gx + s − h‖) / max(1, ‖b‖, ‖h‖)
  double dual_residual = 0.0;  ///< ‖Gᵀz + Aᵀy + c‖ / max(1, ‖c‖)
  double duality_gap = 0.0;    ///< sᵀz / max(1, |cᵀx|)
  double cost = 0.0;           ///< cᵀx in scaled units
  bool warm_started = false;   ///< the accepted run started from the previous solution
  bool trivial = false;        ///< the feasible set was a single point (no iterations)
  /// A warm run was tried: the solve started from the previous solution, whichever run
  /// answered (`iterations` then includes a failed warm run's).
  bool warm_tried = false;
};

/// The structured interior-point solver for Donner2018 eq. 17–21.
class SocpIpm {
 public:
  SocpIpm();
  ~SocpIpm();
  SocpIpm(SocpIpm&&) noexcept;
  SocpIpm& operator=(SocpIpm&&) noexcept;

  /// Sizes all storage for n effectors. May allocate.
  void Prepare(Eigen::Index n);

  /// Solves for positions r and applied wrenches h (3 × n, 6 × n, finite, n == prepared) and
  /// writes h_M (6 × n, preallocated). With `warm` and a stored previous solution of the same
  /// structure, starts from the blend of it with the cold start point and falls back to a cold
  /// restart when that run fails. Does not allocate.
  SocpResult Solve(const Positions& r, const Wrenches& h, const SocpIpmSettings& settings,
                   bool warm, Wrenches* h_M);

  /// Forgets the stored previous solution.
  void ResetWarmStart();

 private:
  std::unique_ptr<socp::Solver> solver_;
};

/// Largest α ≥ 0 (capped at `cap`) with x + α d in the second-order cone Q⁴, for x in its
/// interior. Exposed for tests.
double SocMaxStep(const Eigen::Vector4d& x, const Eigen::Vector4d& d, double cap);

}  // namespace wb
