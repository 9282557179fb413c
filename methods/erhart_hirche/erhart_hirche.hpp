#pragma once
/// \file
/// `erhart_hirche`: the internal wrench as the constraining wrench of the reduced system of the N
/// effectors [Erhart2016 eq. 53–54], with the kinematic constraints of Erhart2015 Sec. III-A
/// (eq. 6–8):
///
///   h'_int = M'^{1/2} (A' M'^{-1/2})† (b' − A' ẍ'^x),    h'_ext = h' − h'_int,
///
/// where M' = blockdiag(m_i I, J_i) are the effectors' apparent inertias, ẍ'^x their commanded
/// accelerations (Problem::commanded_acceleration) and b' the centripetal terms
/// S(ω_o)² (r_j − r_1) of the object's angular velocity ω_o (Erhart2015 eq. 7).
///
/// Computation (O(n), no 6(n−1) × 6n pseudoinverse). Eq. 53 is Gauss' principle of least
/// constraint [Erhart2016 eq. 19] for the reduced system: the constrained accelerations ẍ' minimise
/// (ẍ' − ẍ'^x)ᵀ M' (ẍ' − ẍ'^x) subject to A' ẍ' = b', and h'_c = M'(ẍ' − ẍ'^x). The solutions of
/// A' ẍ' = b' (rigid-body accelerations) are exactly ẍ_i = G_iᵀ a + c_i with a = [p̈; ω̇] ∈ R⁶ free,
/// G_i = [I 0; S(r_i) I] and c_i = [S(ω_o)² r_i; 0] (Erhart2016 eq. 11–12; the differences
/// ẍ_j − ẍ_1 reproduce the rows of A' and b'). Minimising over a gives the 6 × 6 normal equations
///
///   (Σ G_i M_i G_iᵀ) a = Σ G_i M_i (ẍ_i^x − c_i),
///
/// and h_c,i = M_i (G_iᵀ a + c_i − ẍ_i^x). Since h_c = A'ᵀ λ lies in range(A'ᵀ) = null(G)
/// (A' annihilates exactly the rigid motions range(Gᵀ)), G h_int = 0 and G h_M = G h hold.
///
/// Sign: Erhart2016 writes wrenches acting *on* the end-effectors and notes h̄_i = −h_i for the
/// wrench on the object (eq. 22). WrenchBench's h is applied *to* the object, so the
/// internal wrench on the object is h_I,i = −h_c,i = M_i (ẍ_i^x − ẍ_i). This reproduces
/// Donner2018 footnote 2 (f_I,2 = −f_I,1 = −2/3 N).
///
/// The result does not depend on the measured h at all, only on the commanded motion: h_M = h −
/// h_I. At rest (ω_o = 0) with ẍ^x = M'^{-1} h, a = (G M' Gᵀ)⁻¹ G h and h_I = h − M' Gᵀ (G M' Gᵀ)⁻¹
/// G h, i.e. h_M equals `inertia_weighted` [Verginis Remark 1].
///
/// Inputs: every vector (accelerations included) is an inertial quantity expressed in {o};
/// Problem::commanded_acceleration holds ẍ_i^x = M_i^{-1} h_i^x [Erhart2016 eq. 6, 53].
///
/// References: S. Erhart, S. Hirche, "Model and analysis of the interaction dynamics in cooperative
/// manipulation tasks", IEEE T-RO 32(3):672–683, 2016 (Erhart2016); S. Erhart, S. Hirche,
/// "Internal force analysis and load distribution for cooperative multi-robot manipulation",
/// IEEE T-RO 31(5):1238–1243, 2015 (Erhart2015).

#include "framework/method.hpp"

namespace wb {

/// Erhart–Hirche internal wrench from commanded accelerations. O(n), closed form.
class ErhartHircheMethod final : public Method {
 public:
  /// No parameters: inertias, accelerations and ω_o come with the problem.
  struct Params {
    /// Lists no fields.
    void Visit(ParamVisitor&) {}
  };
  /// Static info for the catalogue.
  static MethodInfo StaticInfo();
  /// Creates the method.
  explicit ErhartHircheMethod(const Params&) : Method(StaticInfo()) {}

 protected:
  void DoDecompose(const Problem& p, Decomposition* out) override;
};

}  // namespace wb
