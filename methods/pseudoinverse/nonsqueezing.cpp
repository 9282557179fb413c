#include "methods/pseudoinverse/nonsqueezing.hpp"

#include "framework/core/grasp.hpp"

namespace wb {

MethodInfo NonsqueezingMethod::StaticInfo() {
  MethodInfo info;
  info.capabilities.cost = "O(n) time and memory";
  info.capabilities.max_effectors = 100000;
  info.capabilities.limit_note = "NS";
  info.id = "nonsqueezing";
  info.display_name = "Nonsqueezing pseudoinverse G+\u0394";
  info.citation = "Erhart2015 eq. 10; Donner2018 eq. 7";
  info.summary =
      "equal shares of h_o, torque corrected for each lever: f_i = f_o/n, "
      "t_i = (t_o - r_i x f_o)/n";
  return info;
}

void NonsqueezingMethod::DoDecompose(const Problem& p, Decomposition* out) {
  const Vector6d h_o = ObjectWrench(p.r, p.h);
  const double inv_n = 1.0 / static_cast<double>(p.n());
  for (Eigen::Index i = 0; i < p.n(); ++i) {
    // Block i of G⁺_Δ = (1/n)[I 0; S(r_i)ᵀ I] [Erhart2015 eq. 10]; S(r)ᵀ f = −r × f.
    out->h_M.col(i).head<3>() = inv_n * h_o.head<3>();
    out->h_M.col(i).tail<3>() = inv_n * (h_o.tail<3>() - p.r.col(i).cross(h_o.head<3>()));
  }
}

}  // namespace wb
