#pragma once
/// \file
/// `nonsqueezing`: the "nonsqueezing" pseudoinverse G⁺_Δ of Walker et al. [Erhart2015 eq. 10],
/// used as h_M = G⁺_Δ G h [Donner2018 eq. 7]. G⁺_Δ = (1/n) [I 0; S(r_i)ᵀ I] per effector.
///
/// References: Erhart2015 (S. Erhart, S. Hirche, IEEE T-RO 31(5), 2015); Donner2018.

#include "framework/method.hpp"

namespace wb {

/// Nonsqueezing pseudoinverse decomposition. O(n).
class NonsqueezingMethod final : public Method {
 public:
  /// No parameters.
  struct Params {
    /// Lists no fields.
    void Visit(ParamVisitor&) {}
  };
  /// Static info for the catalogue.
  static MethodInfo StaticInfo();
  /// Creates the method.
  explicit NonsqueezingMethod(const Params&) : Method(StaticInfo()) {}

 protected:
  void DoDecompose(const Problem& p, Decomposition* out) override;
};

}  // namespace wb
