/// \file
/// The collapsed-sum test and the independent certificate of Donner2018 eq. 17–21.
#include "methods/optimization/plausible_problem.hpp"

#include "framework/core/grasp.hpp"
#include "framework/core/measures.hpp"

namespace wb {

bool SumCollapses(const Eigen::Ref<const Eigen::Matrix<double, 3, Eigen::Dynamic>>& v,
                  double sigma) {
  const Vector3d total = v.rowwise().sum();
  const double tn = total.norm();
  if (!(tn > kZeroNorm * sigma)) return false;
  const Vector3d d = total / tn;
  for (Eigen::Index i = 0; i < v.cols(); ++i) {
    const Vector3d y = v.col(i);
    const double along = d.dot(y);
    if ((y - along * d).norm() > kZeroNorm * sigma) return false;
    if (along < -kZeroNorm * sigma) return false;
  }
  return true;
}

double CertificateViolation(const Positions& r, const Wrenches& h, const Wrenches& h_M) {
  const Vector6d eq_residual = ObjectWrench(r, h_M) - ObjectWrench(r, h);
  const double violation = PlausibilityViolation(r, h, h_M);
  return std::max(eq_residual.cwiseAbs().maxCoeff(), violation);
}

}  // namespace wb
