#include "methods/point_mass/point_mass.hpp"

#include "framework/core/grasp.hpp"
#include "framework/core/measures.hpp"

namespace wb {

MethodInfo PointMassMethod::StaticInfo() {
  MethodInfo info;
  info.capabilities.cost = "O(n) time and memory";
  info.capabilities.max_effectors = 100000;
  info.capabilities.limit_note = "measured 27 ms at n = 10^5";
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
  // "≈ 0" relative to the parts only: an absolute floor (kNegligibleAbsolute, meant for the
  // measures) would call every resultant of a problem in piconewtons negligible and break
  // G h_M = G h there.
  MeasureSettings relative;
  relative.negligible_absolute = 0.0;

  // Forces [Donner2018 eq. 22–23]: f_M,i = max(f_i·f̂_o, 0)/P · f_o, P = Σ max(f_j·f̂_o, 0).
  double f_scale = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) f_scale += p.h.col(i).head<3>().norm();
  const double f_o_norm = f_o.norm();
  bool f_negligible = IsNegligible(f_o_norm, f_scale, relative);
  const Vector3d f_dir = f_negligible ? Vector3d::Zero() : Vector3d(f_o / f_o_norm);
  double p_f = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) p_f += std::max(p.h.col(i).head<3>().dot(f_dir), 0.0);
  f_negligible = f_negligible || !(p_f > 0.0);
  // Torques by the same rule on t_o,i (the "approximation" of Donner2018 Sec. III-A).
  double t_scale = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    t_scale += (p.r.col(i).cross(p.h.col(i).head<3>()) + p.h.col(i).tail<3>()).norm();
  }
  const double t_o_norm = t_o.norm();
  bool t_negligible = IsNegligible(t_o_norm, t_scale, relative);
  const Vector3d t_dir = t_negligible ? Vector3d::Zero() : Vector3d(t_o / t_o_norm);
  double p_t = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Vector3d t_o_i = p.r.col(i).cross(p.h.col(i).head<3>()) + p.h.col(i).tail<3>();
    p_t += std::max(t_o_i.dot(t_dir), 0.0);
  }
  t_negligible = t_negligible || !(p_t > 0.0);

  for (Eigen::Index i = 0; i < n; ++i) {
    const Vector3d f = p.h.col(i).head<3>();
    const Vector3d f_m =
        f_negligible ? Vector3d::Zero() : Vector3d(std::max(f.dot(f_dir), 0.0) / p_f * f_o);
    const Vector3d t_o_i = p.r.col(i).cross(f) + p.h.col(i).tail<3>();
    const Vector3d t_o_m =
        t_negligible ? Vector3d::Zero() : Vector3d(std::max(t_o_i.dot(t_dir), 0.0) / p_t * t_o);
    out->h_M.col(i).head<3>() = f_m;
    out->h_M.col(i).tail<3>() = t_o_m - p.r.col(i).cross(f_m);  // t_M,i = t_o,M,i − S(r_i) f_M,i
  }
}

}  // namespace wb
