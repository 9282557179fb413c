#include "methods/one_dimensional/groten_1d.hpp"

#include <cmath>

namespace wb {

MethodInfo Groten1dMethod::StaticInfo() {
  MethodInfo info;
  info.capabilities.cost = "O(1): a closed form for n = 2";
  info.id = "groten_1d";
  info.display_name = "1-D rule (Groten)";
  info.citation = "Donner2018 eq. 8";
  info.summary = "two effectors pushing or pulling along one axis";
  info.capabilities.min_effectors = 2;
  info.capabilities.max_effectors = 2;
  return info;
}

void Groten1dMethod::DoDecompose(const Problem& p, Decomposition* out) {
  const Vector3d f1 = p.h.col(0).head<3>();
  const Vector3d f2 = p.h.col(1).head<3>();
  const double force_scale = f1.norm() + f2.norm();
  const double tol = params_.collinearity_tolerance;

  // The axis: the larger force's direction, else the line through the effectors.
  Vector3d axis = f1.norm() >= f2.norm() ? f1 : f2;
  if (axis.norm() == 0.0) axis = p.r.col(1) - p.r.col(0);
  if (axis.norm() == 0.0) axis = Vector3d::UnitX();
  axis.normalize();

  const double torque_scale =
      force_scale * (p.r.col(0).norm() + p.r.col(1).norm()) + p.h.bottomRows<3>().norm();
  const Vector3d lever = p.r.col(1) - p.r.col(0);
  if (f1.cross(axis).norm() > tol * force_scale || f2.cross(axis).norm() > tol * force_scale) {
    return out->Fail(Status::kNotApplicable, "groten_1d needs both forces on one axis");
  }
  if (p.h.col(0).tail<3>().norm() > tol * torque_scale ||
      p.h.col(1).tail<3>().norm() > tol * torque_scale) {
    return out->Fail(Status::kNotApplicable, "groten_1d needs zero applied torques");
  }
  if (lever.cross(axis).norm() > tol * (lever.norm() + p.r.col(0).norm() + p.r.col(1).norm())) {
    return out->Fail(Status::kNotApplicable,
                     "groten_1d needs the effectors on a line parallel to the force axis");
  }

  const double a1 = f1.dot(axis);
  const double a2 = f2.dot(axis);
  const double compensated = std::abs(a1) + std::abs(a2) - std::abs(a1 + a2);
  const auto sgn = [](double x) { return static_cast<double>((x > 0.0) - (x < 0.0)); };
  for (int i = 0; i < 2; ++i) {
    const double a = i == 0 ? a1 : a2;
    const double f_internal = 0.5 * sgn(a) * compensated;  // [Donner2018 eq. 8]
    out->h_M.col(i).setZero();
    out->h_M.col(i).head<3>() = (a - f_internal) * axis;
  }
}

}  // namespace wb
