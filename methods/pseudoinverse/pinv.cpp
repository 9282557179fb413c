#include "methods/pseudoinverse/pinv.hpp"

#include <Eigen/Cholesky>

#include "framework/core/grasp.hpp"

namespace wb {

MethodInfo PinvMethod::StaticInfo() {
  MethodInfo info;
  info.capabilities.cost = "O(n) time and memory (a 6 x 6 solve of G G^T)";
  info.capabilities.max_effectors = 100000;
  info.capabilities.limit_note = "measured 12 ms at n = 10^5";
  info.id = "pinv";
  info.display_name = "Moore-Penrose pseudoinverse G\u2020";
  info.citation = "Donner2018 eq. 7; Erhart2015 eq. 19-23";
  info.summary = "h_M = G\u2020 G h: the minimum-norm wrench that produces h_o";
  info.invariance_note =
      "not invariant to a change of units: its metric adds N\u00b2 and (N m)\u00b2";
  return info;
}

void PinvMethod::DoDecompose(const Problem& p, Decomposition* out) {
  // G Gᵀ is symmetric positive definite (its diagonal blocks hold n I) [Erhart2015 eq. 21].
  const Matrix6d gram = GraspGram(p.r);
  const Vector6d h_o = ObjectWrench(p.r, p.h);  // [Donner2018 eq. 1]
  const Vector6d lambda = gram.llt().solve(h_o);
  for (Eigen::Index i = 0; i < p.n(); ++i) {
    out->h_M.col(i) = GraspBlockTransposeTimes(p.r.col(i), lambda);  // G† = Gᵀ(GGᵀ)⁻¹ (eq. 23)
  }
}

}  // namespace wb
