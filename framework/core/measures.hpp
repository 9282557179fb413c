#pragma once
/// \file
/// Per-sample measures of Donner2018 Sec. IV: disagreement F_I, T_I (eq. 28), cost J
/// (eq. 17), relative cost γ (eq. 29), load shares α (eq. 25 with θ of eq. 23), energy shares β
/// (eq. 26–27) with the inter-effector energy flow Ė_I, and the plausibility violation of
/// h_M against (19)–(21).
///
/// A measure that the paper calls meaningless for a sample (e.g. α_f when f_o ≈ 0, Donner2018
/// footnote 5) is NaN. "≈ 0" is decided by `MeasureSettings::negligible_relative` and
/// `negligible_absolute` (see `IsNegligible`).

#include "framework/core/decomposition.hpp"
#include "framework/core/problem.hpp"

namespace wb {

/// Relative threshold of "≈ 0": a resultant is negligible below this fraction of the sum of the
/// magnitudes it is made of. 1e-9 is far above double round-off (~1e-16 × n) and far below any
/// physically meaningful resultant in the scenes.
inline constexpr double kNegligibleRelative = 1e-9;
/// Absolute threshold of "≈ 0" in SI units (N, N m, W), for samples where everything is ~0.
inline constexpr double kNegligibleAbsolute = 1e-12;

/// Weights of the cost J of Donner2018 eq. 17: s ∈ {0, 1}, w ∈ [0, 1).
struct CostWeights {
  int s = 0;       ///< 1 includes the force-induced torques ‖t_fM,i‖ in J
  double w = 0.5;  ///< weighting between force and torque norms
};

/// Settings of the per-sample measures.
struct MeasureSettings {
  CostWeights cost;                                  ///< J for γ and `cost` [Donner2018 eq. 17]
  double negligible_relative = kNegligibleRelative;  ///< see kNegligibleRelative
  double negligible_absolute = kNegligibleAbsolute;  ///< see kNegligibleAbsolute
};

/// True when `resultant` is ≈ 0 compared with `scale` (the sum of the parts' magnitudes).
[[nodiscard]] inline bool IsNegligible(double resultant, double scale, const MeasureSettings& settings) {
  return resultant <= settings.negligible_relative * scale + settings.negligible_absolute;
}

/// J(h) = Σ (1−w)‖f_i‖ + s w ‖S(r_i) f_i‖ + w ‖t_i‖ [Donner2018 eq. 17].
double Cost(const Positions& r, const Wrenches& h, const CostWeights& weights);

/// Disagreement measures [Donner2018 eq. 28].
struct Disagreement {
  double F_I = 0.0;  ///< ½ Σ ‖f_I,i‖ [N]
  double T_I = 0.0;  ///< ½ Σ ‖t_o,I,i‖ with t_o,I,i = r_i × f_I,i + t_I,i [N m]
};

/// F_I and T_I of an internal wrench [Donner2018 eq. 28].
Disagreement ComputeDisagreement(const Positions& r, const Wrenches& h_I);

/// F_I and T_I a decomposition reports: the method's own (Decomposition::has_own_disagreement)
/// when it defines them, else eq. 28 of d.h_I. What SampleMeasures::F_I, T_I hold.
Disagreement MethodDisagreement(const Positions& r, const Decomposition& d);

/// γ = 1 − J(h_M)/J(h) [Donner2018 eq. 29]; NaN where J(h) is negligible.
double RelativeCost(double cost_manipulation, double cost_applied, const MeasureSettings& settings);

/// Share weights of Donner2018 eq. 23/25–27 for scalar contributions p_i whose sum is the
/// resultant: share_i = θ · max(p_i / Σp, 0) with θ = 1 − (A − B)/(A + B), A = Σ|p_i|,
/// B = |Σ p_i|. The shares sum to 1. All NaN when |Σ p| is negligible against A.
void ProjectionShares(const Eigen::Ref<const Eigen::VectorXd>& p, const MeasureSettings& settings,
                      Eigen::Ref<Eigen::VectorXd> shares);

/// The largest violation of Donner2018 (19)–(21) by h_M, as a distance: each constraint
/// x_Mᵀ x_M ≤ xᵀ x_M is the ball ‖x_M − x/2‖ ≤ ‖x‖/2, and the violation is how far x_M lies
/// outside it [N or N m], for (x, x_M) ∈ {(f_i, f_M,i), (S(r_i) f_i, S(r_i) f_M,i), (t_i, t_M,i)}.
double PlausibilityViolation(const Positions& r, const Wrenches& h, const Wrenches& h_M);

/// Everything the measures of Donner2018 Sec. IV give for one sample and one method.
struct SampleMeasures {
  double F_I = 0.0;                     ///< [Donner2018 eq. 28], see MethodDisagreement
  double T_I = 0.0;                     ///< [Donner2018 eq. 28], see MethodDisagreement
  double F_I_nullspace = 0.0;           ///< eq. 28 of h_I = h − h_M (= F_I unless own)
  double T_I_nullspace = 0.0;           ///< eq. 28 of h_I = h − h_M (= T_I unless own)
  double cost_manipulation = 0.0;       ///< J(h_M) [Donner2018 eq. 17]
  double cost_applied = 0.0;            ///< J(h)
  double gamma = 0.0;                   ///< [Donner2018 eq. 29]
  double plausibility_violation = 0.0;  ///< see PlausibilityViolation
  double energy_flow_internal = 0.0;  ///< Ė_I = ½(Σ|Ė_i| − |Σ Ė_i|) [W] (NaN without twist)
  Eigen::VectorXd alpha_f;            ///< force load shares α_f,i [Donner2018 eq. 25]
  Eigen::VectorXd alpha_t;            ///< torque load shares α_t,i [Donner2018 eq. 25]
  Eigen::VectorXd beta;               ///< energy shares β_i [Donner2018 eq. 26]
  Eigen::VectorXd beta_lin;           ///< translational energy shares [Donner2018 eq. 27]
  Eigen::VectorXd beta_rot;           ///< rotational energy shares [Donner2018 eq. 27]

  /// Sizes the per-effector vectors (may allocate).
  void Resize(Eigen::Index n);
};

/// Computes all measures of `d` for problem `p`. Load shares depend on h only (Donner2018 Sec.
/// IV-A relates applied forces to the CoM); energy shares use h and the object twist (Appendix
/// A: h, not h_M) and are NaN when the problem has no twist. Sizes `out` when its vectors do not
/// have p.n() entries (which allocates); allocation-free once `out` is sized.
void ComputeMeasures(const Problem& p, const Decomposition& d, const MeasureSettings& settings,
                     SampleMeasures* out);

/// Load shares only (α_f, α_t) of the applied wrench [Donner2018 eq. 25].
void LoadShares(const Positions& r, const Wrenches& h, const MeasureSettings& settings,
                Eigen::Ref<Eigen::VectorXd> alpha_f, Eigen::Ref<Eigen::VectorXd> alpha_t);

}  // namespace wb
