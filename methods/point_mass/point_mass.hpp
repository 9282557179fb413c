#pragma once
/// \file
/// `pm`: the point-mass approximation [Donner2018 Sec. III-A, last paragraph; eq. 22–23], after
/// Medina et al. Forces by eq. 22 with θ of eq. 23; torques by the same rule applied to the
/// resultant torques t_o,i = S(r_i) f_i + t_i (eq. 4); the manipulation torque at the contact is
/// t_M,i = t_o,M,i − S(r_i) f_M,i, so that G h_M = h_o.
///
/// With p_i = x_i·x̂_o and P = Σ max(p_j, 0), eq. 22–23 reduce to x_M,i = max(p_i, 0)/P · x_o
/// (θ = ‖x_o‖/P); projecting on the unit vector x̂_o keeps every intermediate at the magnitude of
/// the x_i (no squares that underflow or overflow). A negligible resultant, ‖x_o‖ ≤ 1e-9 Σ‖x_i‖
/// (relative only, so the rule does not depend on the unit of force), makes all of that quantity
/// internal.
///
/// Reference: Donner2018 (P. Donner, S. Endo, M. Buss, IEEE T-RO 34(4):1017–1036, 2018).

#include "framework/method.hpp"

namespace wb {

/// Point-mass approximation. O(n), closed form.
class PointMassMethod final : public Method {
 public:
  /// No parameters.
  struct Params {
    /// Lists no fields.
    void Visit(ParamVisitor&) {}
  };
  /// Static info for the catalogue.
  static MethodInfo StaticInfo();
  /// Creates the method.
  explicit PointMassMethod(const Params&) : Method(StaticInfo()) {}

 protected:
  void DoDecompose(const Problem& p, Decomposition* out) override;
};

}  // namespace wb
