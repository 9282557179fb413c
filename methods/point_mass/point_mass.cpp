#include "methods/point_mass/point_mass.hpp"

#include "framework/core/grasp.hpp"
#include "framework/core/measures.hpp"

namespace wb {

MethodInfo PointMassMethod::StaticInfo() {
  MethodInfo info;
  info.id = "pm";
  info.display_name = "Point-mass approximation";
  info.citation = "Donner2018 Sec. III-A, eq. 22-23";
  info.summary = "projections onto the resultant force and resultant torque, shared by theta";
  return info;
}

void PointMassMethod::DoDecompose(const Problem& p, Decomposition* out) {
  const Eigen::Index n = p.n();
  const Vector6d h_o = ObjectWrench(p.r, p.h);
  const Vector3d f_o = h_o.head<3>();
  const Vector3d t_o = h_o.tail<3>();

  // Forces [Donner2018 eq. 22–23]: f_M,i = max(f_i·f_o, 0)/P · f_o.
  double p_f = 0.0;
  double f_scale = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    p_f += std::max(p.h.col(i).head<3>().dot(f_o), 0.0);
    f_scale += p.h.col(i).head<3>().norm();
  }
  const bool f_negligible = IsNegligible(f_o.norm(), f_scale, MeasureSettings{}) || !(p_f > 0.0);
  // Torques by the same rule on t_o,i (the "approximation" of Donner2018 Sec. III-A).
  double p_t = 0.0;
  double t_scale = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Vector3d t_o_i = p.r.col(i).cross(p.h.col(i).head<3>()) + p.h.col(i).tail<3>();
    p_t += std::max(t_o_i.dot(t_o), 0.0);
    t_scale += t_o_i.norm();
  }
  const bool t_negligible = IsNegligible(t_o.norm(), t_scale, MeasureSettings{}) || !(p_t > 0.0);

  for (Eigen::Index i = 0; i < n; ++i) {
    const Vector3d f = p.h.col(i).head<3>();
    const Vector3d f_m = f_negligible ? Vector3d::Zero()
                                      : Vector3d(std::max(f.dot(f_o), 0.0) / p_f * f_o);
    const Vector3d t_o_i = p.r.col(i).cross(f) + p.h.col(i).tail<3>();
    const Vector3d t_o_m = t_negligible ? Vector3d::Zero()
                                        : Vector3d(std::max(t_o_i.dot(t_o), 0.0) / p_t * t_o);
    out->h_M.col(i).head<3>() = f_m;
    out->h_M.col(i).tail<3>() = t_o_m - p.r.col(i).cross(f_m);  // t_M,i = t_o,M,i − S(r_i) f_M,i
  }
}

}  // namespace wb
