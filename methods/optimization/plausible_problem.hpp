#pragma once
/// \file
/// The problem of Donner2018 eq. 17–21, stated once for `opt` and both of its backends: the
/// wrench scale σ in which both solve, the tolerances at which a norm counts as zero or a grasp
/// direction as unconstrained, the degenerate cases of one effector (a ball that is a point or
/// a line becomes an equality), and the independent certificate that checks any answer in SI
/// units. The cost weights are framework/core/measures.hpp's CostWeights.

#include <algorithm>

#include "framework/core/types.hpp"

namespace wb {

/// A norm below this fraction of the wrench scale σ counts as exactly zero: its ball is a point
/// and becomes an equality. The restriction is always inside the true feasible set (0 and the
/// projection of x onto a line through 0 lie on the ball ‖x_M − x/2‖ ≤ ‖x‖/2), so it never
/// produces an implausible h_M; it only moves the optimum by O(1e-13 σ).
inline constexpr double kZeroNorm = 1e-13;
/// Singular values of the grasp equalities below this fraction of the largest are directions
/// that G does not constrain for the free variables (e.g. all forces fixed). The SVD of the
/// 6 × 6 triangular factor resolves singular values down to ~1e-16 σ_max, so 1e-12 separates
/// structural zeros from genuine (if small) ones reliably.
inline constexpr double kRankTolerance = 1e-12;

/// The wrench scale σ = max_i max(‖f_i‖, ‖t_i‖, ‖S(r_i) f_i‖): J is positively homogeneous and
/// (18)–(21) scale with h, so solving for h/σ and multiplying back is exact; it keeps 1e-9 N and
/// 1e6 N problems at unit scale, and it is the scale of every tolerance. 0 when every applied
/// norm is zero, +inf or NaN on overflow. Inline, so that the ipm's per-ISA versions compute
/// it with their own arithmetic.
[[gnu::always_inline]] inline double WrenchScale(const Positions& r, const Wrenches& h) {
  double sigma = 0.0;
  for (Eigen::Index i = 0; i < h.cols(); ++i) {
    const Vector3d f = h.col(i).head<3>();
    sigma = std::max({sigma, f.norm(), h.col(i).tail<3>().norm(), r.col(i).cross(f).norm()});
  }
  return sigma;
}

/// Which of one effector's balls (19)–(21) are equalities, from its scaled applied force a and
/// torque c, ‖r_i‖ and b̂ = r̂ × a.
struct EffectorCase {
  bool f_fixed = false;  ///< (19) is the point f_M,i = f_i
  /// (20) is S(r_i) f_M,i = S(r_i) f_i (f_i ∥ r_i): f_M,i = f_⊥ + r̂ z, f_⊥ = f_i − r̂ r̂ᵀ f_i
  bool line = false;
  bool t_fixed = false;  ///< (21) is the point t_M,i = t_i
  bool has_b2 = false;   ///< (20) is a proper ball (its cone exists)
};

/// The case of one effector. `forces_collapsed` / `torques_collapsed` (see SumCollapses) fix the
/// forces / torques of every effector.
[[gnu::always_inline]] inline EffectorCase ClassifyEffector(const Vector3d& a, const Vector3d& c,
                                                            double rn, const Vector3d& bhat,
                                                            bool forces_collapsed,
                                                            bool torques_collapsed) {
  EffectorCase e;
  e.f_fixed = a.norm() <= kZeroNorm || forces_collapsed;
  e.line = !e.f_fixed && rn > 0.0 && bhat.norm() <= kZeroNorm;
  e.t_fixed = c.norm() <= kZeroNorm || torques_collapsed;
  e.has_b2 = !e.f_fixed && !e.line && rn > 0.0;
  return e;
}

/// True when every column y_i of `v` (3 × n) is a nonnegative multiple of d = Σ y_i/‖Σ y_i‖ up
/// to a perpendicular component of kZeroNorm σ, and Σ y_i ≠ 0 relative to σ. The first three
/// rows of (18) are Σ f_M,i = f_o, and on ball (19) d·f_M,i ≤ (d·f_i + ‖f_i‖)/2 for any unit d,
/// with equality only at f_M,i = f_i when f_i is a nonnegative multiple of d. So when the
/// applied forces collapse, f_M,i = f_i is the only feasible choice and the feasible set has
/// an empty interior in those variables; likewise for the torques once the forces are fixed
/// (rows 4–6 of (18) reduce to Σ t_M,i = Σ t_i and (21) is the same ball).
/// [Donner2018 eq. 18, 19, 21]
bool SumCollapses(const Eigen::Ref<const Eigen::Matrix<double, 3, Eigen::Dynamic>>& v,
                  double sigma);

/// The independent certificate of an answer h_M in SI units: the larger of the largest
/// violation of the grasp equalities G h_M = G h [Donner2018 eq. 18] and that of the balls
/// (19)–(21) (PlausibilityViolation) [N or N m].
double CertificateViolation(const Positions& r, const Wrenches& h, const Wrenches& h_M);

}  // namespace wb
