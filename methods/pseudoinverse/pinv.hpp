#pragma once
/// \file
/// `pinv`: Moore–Penrose decomposition h_M = G† G h, h_I = (I − G† G) h [Donner2018 eq. 7],
/// with G† = Gᵀ (G Gᵀ)⁻¹ [Erhart2015 eq. 21–23].
///
/// References: P. Donner, S. Endo, M. Buss, "Physically plausible wrench decomposition for
/// multieffector object manipulation", IEEE T-RO 34(4), 2018 (Donner2018); S. Erhart,
/// S. Hirche, "Internal force analysis and load distribution for cooperative multi-robot
/// manipulation", IEEE T-RO 31(5), 2015 (Erhart2015).

#include "framework/method.hpp"

namespace wb {

/// Moore–Penrose pseudoinverse decomposition. O(n): G Gᵀ is 6 × 6.
class PinvMethod final : public Method {
 public:
  /// No parameters.
  struct Params {
    /// Lists no fields.
    void Visit(ParamVisitor&) {}
  };
  /// Static info for the catalogue.
  static MethodInfo StaticInfo();
  /// Creates the method.
  explicit PinvMethod(const Params&) : Method(StaticInfo()) {}

 protected:
  void DoDecompose(const Problem& p, Decomposition* out) override;
};

}  // namespace wb
