#pragma once
/// \file
/// `inertia_weighted`: the inertia-weighted generalised inverse G* = M Gᵀ (G M Gᵀ)⁻¹ with
/// M = blockdiag(m_i I, J_i) the effectors' apparent inertias [Verginis Sec. III, Remark 1],
/// used as h_M = G* G h.
///
/// Reference: C. K. Verginis, M. Mastellaro, D. V. Dimarogonas, "Energy-optimal cooperative
/// manipulation via provable internal-force regulation" (Verginis).

#include "framework/method.hpp"

namespace wb {

/// Inertia-weighted decomposition. Needs Problem::mass and rotational_inertia. O(n).
class InertiaWeightedMethod final : public Method {
 public:
  /// No parameters: the weights are the problem's inertias.
  struct Params {
    /// Lists no fields.
    void Visit(ParamVisitor&) {}
  };
  /// Static info for the catalogue.
  static MethodInfo StaticInfo();
  /// Creates the method.
  explicit InertiaWeightedMethod(const Params&) : Method(StaticInfo()) {}

 protected:
  void DoDecompose(const Problem& p, Decomposition* out) override;
};

}  // namespace wb
