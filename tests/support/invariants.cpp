#include "tests/support/invariants.hpp"

#include "framework/core/grasp.hpp"

namespace wb::testing {

double WrenchScale(const Problem& p) {
  double lever = p.r.size() > 0 ? p.r.colwise().norm().maxCoeff() : 0.0;
  double h = p.h.size() > 0 ? p.h.cwiseAbs().maxCoeff() : 0.0;
  return std::max(1.0, h * (1.0 + lever) * static_cast<double>(p.n()));
}

double RelativeDifference(const Wrenches& a, const Wrenches& b, double scale) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, scale);
}

::testing::AssertionResult SatisfiesDecompositionInvariants(const Problem& p,
                                                            const Decomposition& d, double tol) {
  const double scale = WrenchScale(p);
  const Vector6d h_o = ObjectWrench(p.r, p.h);
  const double e_manip = (ObjectWrench(p.r, d.h_M) - h_o).cwiseAbs().maxCoeff() / scale;
  const double e_null = ObjectWrench(p.r, d.h_I).cwiseAbs().maxCoeff() / scale;
  const double e_sum = (d.h_M + d.h_I - p.h).cwiseAbs().maxCoeff() / scale;
  if (e_manip > tol) return ::testing::AssertionFailure() << "G h_M != G h: rel " << e_manip;
  if (e_null > tol) return ::testing::AssertionFailure() << "G h_I != 0: rel " << e_null;
  if (e_sum > tol) return ::testing::AssertionFailure() << "h_M + h_I != h: rel " << e_sum;
  return ::testing::AssertionSuccess();
}

}  // namespace wb::testing
