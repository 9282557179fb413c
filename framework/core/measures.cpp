#include "framework/core/measures.hpp"

#include <cmath>
#include <limits>

#include "framework/core/grasp.hpp"

namespace wb {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Distance of x_M outside the ball ‖x_M − x/2‖ ≤ ‖x‖/2, equivalent to x_Mᵀx_M ≤ xᵀx_M
// [Donner2018 eq. 37].
double BallViolation(const Vector3d& x, const Vector3d& x_m) {
  const double outside = (x_m - 0.5 * x).norm() - 0.5 * x.norm();
  return outside > 0.0 ? outside : 0.0;
}

}  // namespace

double Cost(const Positions& r, const Wrenches& h, const CostWeights& weights) {
  double j = 0.0;
  for (Eigen::Index i = 0; i < r.cols(); ++i) {
    const Vector3d f = h.col(i).head<3>();
    j += (1.0 - weights.w) * f.norm() +
         weights.w * h.col(i).tail<3>().norm();  // [Donner2018 eq. 17]
    if (weights.s != 0) j += weights.w * r.col(i).cross(f).norm();
  }
  return j;
}

Disagreement ComputeDisagreement(const Positions& r, const Wrenches& h_I) {
  Disagreement d;
  for (Eigen::Index i = 0; i < r.cols(); ++i) {
    const Vector3d f = h_I.col(i).head<3>();
    d.F_I += f.norm();
    d.T_I += (r.col(i).cross(f) + h_I.col(i).tail<3>()).norm();  // t_o,I,i [Donner2018 eq. 4]
  }
  d.F_I *= 0.5;  // [Donner2018 eq. 28]
  d.T_I *= 0.5;
  return d;
}

Disagreement MethodDisagreement(const Positions& r, const Decomposition& d) {
  if (!d.has_own_disagreement) return ComputeDisagreement(r, d.h_I);
  Disagreement own;
  own.F_I = d.own_F_I;
  own.T_I = d.own_T_I;
  return own;
}

double RelativeCost(double cost_manipulation, double cost_applied,
                    const MeasureSettings& settings) {
  if (!(cost_applied > settings.negligible_absolute)) return kNaN;
  return 1.0 - cost_manipulation / cost_applied;  // [Donner2018 eq. 29]
}

void ProjectionShares(const Eigen::Ref<const Eigen::VectorXd>& p, const MeasureSettings& settings,
                      Eigen::Ref<Eigen::VectorXd> shares) {
  const double total = p.sum();
  const double a = p.cwiseAbs().sum();  // A_x [Donner2018 eq. 23]
  const double b = std::abs(total);     // B_x
  if (!std::isfinite(total) || IsNegligible(b, a, settings)) {
    shares.setConstant(kNaN);
    return;
  }
  const double theta = 1.0 - (a - b) / (a + b);  // [Donner2018 eq. 23]
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    shares(i) = theta * std::max(p(i) / total, 0.0);  // [Donner2018 eq. 25–27]
  }
}

double PlausibilityViolation(const Positions& r, const Wrenches& h, const Wrenches& h_M) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < r.cols(); ++i) {
    const Vector3d f = h.col(i).head<3>();
    const Vector3d f_m = h_M.col(i).head<3>();
    worst = std::max(worst, BallViolation(f, f_m));                                    // (19)
    worst = std::max(worst, BallViolation(r.col(i).cross(f), r.col(i).cross(f_m)));    // (20)
    worst = std::max(worst, BallViolation(h.col(i).tail<3>(), h_M.col(i).tail<3>()));  // (21)
  }
  return worst;
}

void SampleMeasures::Resize(Eigen::Index n) {
  alpha_f.resize(n);
  alpha_t.resize(n);
  beta.resize(n);
  beta_lin.resize(n);
  beta_rot.resize(n);
}

void LoadShares(const Positions& r, const Wrenches& h, const MeasureSettings& settings,
                Eigen::Ref<Eigen::VectorXd> alpha_f, Eigen::Ref<Eigen::VectorXd> alpha_t) {
  const Vector6d h_o = ObjectWrench(r, h);
  const Vector3d f_o = h_o.head<3>();
  const Vector3d t_o = h_o.tail<3>();
  const double f_norm = f_o.norm();
  const double t_norm = t_o.norm();
  // Projections onto the resultant: α_f,i uses f_i·f̂_o, α_t,i uses t_o,i·t̂_o [Donner2018 eq. 25].
  // The share functions decide negligibility from the projections' own scale.
  for (Eigen::Index i = 0; i < r.cols(); ++i) {
    const Vector3d f = h.col(i).head<3>();
    alpha_f(i) = f_norm > 0.0 ? f.dot(f_o) / f_norm : 0.0;
    alpha_t(i) = t_norm > 0.0 ? (r.col(i).cross(f) + h.col(i).tail<3>()).dot(t_o) / t_norm : 0.0;
  }
  // Projection scale for negligibility: Σ‖x_i‖ of the parts, not of their projections, so that a
  // vanishing resultant of large opposing parts is recognised.
  double f_scale = 0.0;
  double t_scale = 0.0;
  for (Eigen::Index i = 0; i < r.cols(); ++i) {
    const Vector3d f = h.col(i).head<3>();
    f_scale += f.norm();
    t_scale += (r.col(i).cross(f) + h.col(i).tail<3>()).norm();
  }
  if (IsNegligible(f_norm, f_scale, settings)) {
    alpha_f.setConstant(kNaN);
  } else {
    ProjectionShares(alpha_f, settings, alpha_f);
  }
  if (IsNegligible(t_norm, t_scale, settings)) {
    alpha_t.setConstant(kNaN);
  } else {
    ProjectionShares(alpha_t, settings, alpha_t);
  }
}

void ComputeMeasures(const Problem& p, const Decomposition& d, const MeasureSettings& settings,
                     SampleMeasures* out) {
  const Eigen::Index n = p.n();
  if (out->alpha_f.size() != n || out->alpha_t.size() != n || out->beta.size() != n ||
      out->beta_lin.size() != n || out->beta_rot.size() != n) {
    out->Resize(n);  // allocates; a caller in a loop sizes `out` once
  }
  const Disagreement nullspace = ComputeDisagreement(p.r, d.h_I);
  out->F_I_nullspace = nullspace.F_I;
  out->T_I_nullspace = nullspace.T_I;
  out->F_I = d.has_own_disagreement ? d.own_F_I : nullspace.F_I;
  out->T_I = d.has_own_disagreement ? d.own_T_I : nullspace.T_I;
  out->cost_manipulation = Cost(p.r, d.h_M, settings.cost);
  out->cost_applied = Cost(p.r, p.h, settings.cost);
  out->gamma = RelativeCost(out->cost_manipulation, out->cost_applied, settings);
  out->plausibility_violation = PlausibilityViolation(p.r, p.h, d.h_M);
  LoadShares(p.r, p.h, settings, out->alpha_f, out->alpha_t);

  if (!p.has_twist) {
    out->beta.setConstant(kNaN);
    out->beta_lin.setConstant(kNaN);
    out->beta_rot.setConstant(kNaN);
    out->energy_flow_internal = kNaN;
    return;
  }
  // Ė_lin,i = f_iᵀ ṗ_o, Ė_rot,i = t_o,iᵀ ω_o, Ė_i = Ė_lin,i + Ė_rot,i [Donner2018 Sec. IV-B].
  // The shares are computed from h, not h_M [Donner2018 Appendix A].
  double abs_sum = 0.0;
  double sum = 0.0;
  for (Eigen::Index i = 0; i < p.n(); ++i) {
    const Vector3d f = p.h.col(i).head<3>();
    const Vector3d t_o_i = p.r.col(i).cross(f) + p.h.col(i).tail<3>();
    out->beta_lin(i) = f.dot(p.linear_velocity);
    out->beta_rot(i) = t_o_i.dot(p.angular_velocity);
    out->beta(i) = out->beta_lin(i) + out->beta_rot(i);
    abs_sum += std::abs(out->beta(i));
    sum += out->beta(i);
  }
  out->energy_flow_internal = 0.5 * (abs_sum - std::abs(sum));  // Ė_I [Donner2018 Sec. IV-B]
  ProjectionShares(out->beta, settings, out->beta);             // [Donner2018 eq. 26]
  ProjectionShares(out->beta_lin, settings, out->beta_lin);     // [Donner2018 eq. 27]
  ProjectionShares(out->beta_rot, settings, out->beta_rot);
}

}  // namespace wb
