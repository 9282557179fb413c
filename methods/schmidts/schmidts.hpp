#pragma once
/// \file
/// `schmidts`: the internal-force maximisation of Schmidts et al. (2016), as Donner2018 Sec. III
/// and Fig. 5(c) extends it: maximise the internal forces f_Iᵀ f_I = Σ ‖f_I,i‖²
/// (f_I,i = f_i − f_M,i) subject to Donner2018 (18)–(21) [Donner2018 Fig. 5(c): "maximization
/// of internal force J = f_Iᵀ f_I as proposed in [25] also subject to (18)–(21)"]. Non-convex (a convex function is maximised),
/// so it is solved by Ipopt from several seeded starts and the best local optimum is reported.
/// It exists to show why Donner2018 minimises h_M instead: its manipulation forces are not
/// parallel to f_o and both Σ‖f_I,i‖ and Σ‖f_M,i‖ come out larger than necessary (Fig. 5(c)).
///
/// Formulation (smooth, all constraints quadratic): variables h_M ∈ R^{6n};
///   max Σ_i ‖f_i − f_M,i‖²                            [Donner2018 Fig. 5(c)]
///   s.t. G h_M = G h                                   [Donner2018 eq. 18]
///        f_M,iᵀ f_M,i − f_iᵀ f_M,i ≤ 0                   [eq. 19]
///        ‖S(r_i) f_M,i‖² − (S(r_i) f_i)ᵀ S(r_i) f_M,i ≤ 0  [eq. 20]
///        t_M,iᵀ t_M,i − t_iᵀ t_M,i ≤ 0                   [eq. 21]
/// A zero applied component (f_i = 0 or t_i = 0) makes its ball a point: the variables are fixed
/// at 0 by bounds instead of a degenerate constraint; (20) is dropped when r_i = 0.
///
/// Scaling: the problem is solved for h / σ, σ = max |h| entry, and h_M scaled back by σ; (18)–(21)
/// are homogeneous and the objective scales with σ², so this changes nothing but makes Ipopt's
/// absolute tolerances relative (without it a problem in nanonewtons found no feasible start).
/// Ipopt's bound relaxation is off (bound_relax_factor = 0), so (19)–(21) hold at the returned
/// point rather than to an absolute 1e-8 of their squared form.
///
/// Starts: start 0 is h_M = h/2 (the centres of the balls); start k ≥ 1 draws each x_M,i
/// uniformly from its ball of (19)/(21) (std::mt19937_64 seeded with `seed`). Every start runs to
/// Ipopt's tolerance; the feasible local optimum of largest f_Iᵀf_I is returned. Status ok when
/// that start converged (Solve_Succeeded or Solved_To_Acceptable_Level), otherwise failed with
/// Ipopt's status; `iterations` is the total over the starts, `primal_residual` the best start's
/// largest constraint violation relative to σ (see Scaling).
///
/// The torques enter through the constraints only: t_M,i is whatever (18) and (21) allow at the
/// maximising forces (not unique in general). Donner2018 Sec. III also writes the objective as
/// h_Iᵀ h_I (the paragraph before Proposition 2); that sum adds N² and (N m)², so its optimum
/// depends on the units, and Fig. 5(c), the only example computed with it, uses f_Iᵀ f_I.
///
/// Deviation: Schmidts et al. maximise f_Iᵀ f_I with (19) only; (20)–(21) are Donner2018's
/// extension. Like Donner2018 (which used MATLAB fmincon, footnote 8) this is a local method:
/// more starts give a better chance of the global maximum, never a guarantee.
///
/// References: A. M. Schmidts, M. Schneider, M. Kühne, A. Peer, "A new interaction force
/// decomposition maximizing compensating forces under physical work constraints", Proc. IEEE ICRA
/// 2016, pp. 4922–4929; Donner2018 Sec. III, Fig. 5(c).

#include <cstdint>

#include "framework/method.hpp"

namespace wb {

/// Multi-start Ipopt maximisation of f_Iᵀ f_I under (18)–(21). Slow: not for time series.
class SchmidtsMethod final : public Method {
 public:
  /// Parameters of `schmidts`.
  struct Params {
    int starts = 8;            ///< number of Ipopt starts (start 0 is h_M = h/2)
    int seed = 2016;           ///< seed of the random starts
    int max_iterations = 500;  ///< Ipopt max_iter per start
    double tolerance = 1e-10;  ///< Ipopt tol per start
    /// Lists the fields.
    void Visit(ParamVisitor& v);
  };
  /// Static info for the catalogue.
  static MethodInfo StaticInfo();
  /// Creates the method.
  explicit SchmidtsMethod(const Params& params) : Method(StaticInfo()), params_(params) {}
  /// Lists the parameters.
  void VisitParams(ParamVisitor& v) override { params_.Visit(v); }

 protected:
  void DoDecompose(const Problem& p, Decomposition* out) override;

 private:
  Params params_;
};

}  // namespace wb
