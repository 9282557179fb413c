#pragma once
/// \file
/// `virtual_linkage`: the virtual linkage of Williams & Khatib (1993) as Donner2018 Sec. II-B and
/// V-B uses it. Internal forces are the tensions of virtual prismatic links between the effectors;
/// the applied moments are internal (they lock virtual spherical joints at the grasp points); the
/// manipulation wrench is produced by forces only.
///
/// Construction implemented (c = centroid of the r_i, ρ_i = r_i − c, n ≥ 2):
///
/// 1. Manipulation part = minimum-norm forces-only distribution of the full resultant h_o = G h
///    (Williams & Khatib's resultant forces with zero tensions and zero internal moments):
///    minimise Σ‖f_M,i‖² s.t. Σ f_M,i = f_o, Σ r_i × f_M,i = t_o. Its solution is
///    f_M,i = f_o/n + λ × ρ_i with K λ = t_o − c × f_o, K = Σ (‖ρ_i‖² I − ρ_i ρ_iᵀ); t_M,i = 0.
///    Such a "rigid-field" distribution has (f_M,i − f_M,j)·(r_i − r_j) = 0 for every pair, i.e.
///    zero tension in every link, which is why it is the tension-free part.
/// 2. Hence h_I = h − h_M: t_I,i = t_i (every applied moment is internal) and f_I,i = f_i − f_M,i.
///    f_I splits into (a) the minimum-norm forces that compensate the applied moments
///    (Σ = 0, Σ r_i × (·) = −Σ t_i) and (b) the null-space forces f_null = (I − G_f† G_f) f, which
///    are reproduced by link tensions: f_null,i = Σ_j τ_ij (r_i − r_j)/‖r_i − r_j‖ (τ > 0 pulls the
///    effectors apart).
/// 3. Tensions τ = E⁺ f_null with E the 3n × n(n−1)/2 matrix of unit link directions. For n = 3
///    (non-collinear) and n = 4 (non-coplanar) E has full column rank 3n − 6 and the tensions are
///    unique. For n ≥ 5 there are n(n−1)/2 > 3n − 6 links: the tensions are the minimum-norm ones
///    (a statically indeterminate truss; Williams & Khatib choose a determinate set of links
///    instead, which depends on the labelling). For n ≥ 8 the same τ is computed from the
///    3n × 3n matrix E Eᵀ, τ = Eᵀ (E Eᵀ)⁺ f_null: O(n³) time and O(n²) memory instead of O(n⁴)
///    and O(n³).
///
/// n = 2 (one link): forces cannot produce a moment about the link axis e, so the axial resultant
/// moment is shared equally as manipulation moments, t_M,i = ½ (t_o·e) e (minimum norm), and the
/// rest of step 1 applies with K restricted to its range. Internal quantities: the tension τ, the
/// twist ½ (t_1 − t_2)·e, and the bending moments b_i = t_i − (t_i·e) e (perpendicular applied
/// moments, internal at the locked joints) with their compensating transverse forces.
///
/// Degenerate geometry, handled, status ok with an explanatory `message`:
/// - collinear effectors (n ≥ 3): K is singular (no force moment about the line): the line's axial
///   moment is shared as in the n = 2 case; the transverse ("bending") internal force modes are
///   not link tensions, so the tensions are the least-squares fit and the part of f_null they miss
///   is reported (last auxiliary entry);
/// - coplanar effectors (n ≥ 4, e.g. four in a plane): the links are in the plane, so the
///   out-of-plane internal force modes are not tensions; same treatment;
/// - coincident effectors: no lever arms; the whole resultant moment is shared equally as
///   manipulation moments; links between coincident effectors carry no tension.
/// The rank decisions use a relative threshold of 1e-10 (eigenvalues of K against its trace,
/// pivots of E, or of E Eᵀ for n ≥ 8): the virtual linkage itself is discontinuous there
/// (tensions and compensating forces grow like 1/distance from the degenerate configuration).
/// Lever arms below 1e-12 of max‖r_i‖ are the rounding noise of subtracting the centroid and
/// count as zero, so effectors that coincide away from the CoM are recognised as coincident.
///
/// Auxiliary output (MethodInfo::auxiliary): n ≥ 3: tensions τ_ij in pair order (0,1), (0,2), …,
/// (0,n−1), (1,2), …, (n−2,n−1), then ‖f_null − E τ‖ [N]; n = 2: [τ_01, twist, b_0 (3), b_1 (3)].
///
/// Measures (the method's own F_I, T_I, Decomposition::has_own_disagreement): Williams & Khatib
/// define the internal wrench as the link tensions' forces f_τ,i = Σ_j τ_ij e_ij (e_ij the unit
/// vector from r_j to r_i) and the applied moments held by the locked spherical joints,
/// t_i − t_M,i (every applied moment except the null(K) part shared in step 1, which is zero
/// for non-collinear effectors). F_I and T_I are eq. 28 of that wrench:
/// F_I = ½ Σ ‖f_τ,i‖, T_I = ½ Σ ‖r_i × f_τ,i + t_i − t_M,i‖. This reproduces Donner2018 Sec.
/// V-B: for two effectors F_I = |τ| is the absolute axial force at the beam centre, so F_I = 0
/// in pure rotation and F_I ≠ 0 for load shares α ≠ 0.5, and every applied z torque is
/// internal (T_I = ½ Σ |t_iz| on the beam). That internal wrench is not in null(G) when
/// Σ t_i ≠ 0, so h_M stays the forces-only distribution above (G h_M = G h) and h_I = h − h_M
/// also holds the forces that compensate the applied moments (step 2); eq. 28 of that h_I is
/// reported as F_I_nullspace, T_I_nullspace. Bending internal forces of collinear/coplanar
/// effectors that no tension reproduces are not in F_I (the linkage has no element carrying
/// them); their size is the last auxiliary entry.
///
/// References: D. Williams, O. Khatib, "The virtual linkage: a model for internal forces in
/// multi-grasp manipulation", Proc. IEEE ICRA 1993, pp. 1025–1030; Donner2018 (P. Donner,
/// S. Endo, M. Buss, IEEE T-RO 34(4), 2018) Sec. II-B, V-B.

#include <Eigen/QR>

#include "framework/method.hpp"

namespace wb {

/// Virtual-linkage decomposition. O(n³) in the tension fit (a dense least squares).
class VirtualLinkageMethod final : public Method {
 public:
  /// No parameters.
  struct Params {
    /// Lists no fields.
    void Visit(ParamVisitor&) {}
  };
  /// Static info for the catalogue.
  static MethodInfo StaticInfo();
  /// Creates the method.
  explicit VirtualLinkageMethod(const Params&) : Method(StaticInfo()) {}

 protected:
  void DoPrepare(Eigen::Index n) override;
  void DoDecompose(const Problem& p, Decomposition* out) override;

 private:
  /// What fitting the link tensions found.
  struct TensionFit {
    double max_length = 0.0;       ///< longest distance between two effectors [m]
    Eigen::Index link_rank = 0;    ///< rank of E (or E Eᵀ)
    double residual = 0.0;         ///< ‖E τ − f_null‖ [N]
    bool coincident_pair = false;  ///< some link has no direction
  };
  /// Step 3: the link tensions τ = E⁺ f_null (tension_) and their forces E τ (tension_force_).
  TensionFit FitTensions(const Positions& r);
  /// τ = E⁺ f_null with E assembled (fewer than 8 effectors); `link(i, j)` is
  /// the unit direction of link (i, j).
  template <class Link>
  void FitTensionsByLinks(Eigen::Index n, const Link& link, TensionFit* fit);
  /// τ = Eᵀ (E Eᵀ)⁺ f_null with E Eᵀ assembled link by link (many effectors).
  template <class Link>
  void FitTensionsByGram(Eigen::Index n, const Link& link, TensionFit* fit);

  Eigen::MatrixXd links_;          // E, 3n × n(n−1)/2 (fewer than 8 effectors)
  Eigen::MatrixXd gram_;           // E Eᵀ, 3n × 3n (8 or more effectors)
  Eigen::VectorXd y_;              // (E Eᵀ)⁺ f_null, then E τ − f_null (8 or more effectors)
  Eigen::VectorXd f_null_;         // (I − G_f† G_f) f, 3n
  Eigen::VectorXd tension_;        // τ
  Eigen::VectorXd tension_force_;  // E τ, the link tensions' forces per effector, 3n
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod_;
};

}  // namespace wb
