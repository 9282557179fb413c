#include "tests/support/invariants.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "framework/core/grasp.hpp"
#include "framework/core/measures.hpp"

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

::testing::AssertionResult SatisfiesRelativeDecompositionInvariants(const Problem& p,
                                                                    const Decomposition& d,
                                                                    double tol,
                                                                    const Wrenches* other_terms) {
  double force_scale = 0.0;
  double torque_scale = 0.0;
  double worst_sum = 0.0;  // largest |h_M + h_I − h| relative to its effector's magnitudes
  for (Eigen::Index i = 0; i < p.n(); ++i) {
    const double f = p.h.col(i).head<3>().norm();
    const double f_m = d.h_M.col(i).head<3>().norm();
    const double f_x = other_terms != nullptr ? other_terms->col(i).head<3>().norm() : 0.0;
    const double t_x = other_terms != nullptr ? other_terms->col(i).tail<3>().norm() : 0.0;
    force_scale += f + f_m + f_x;
    torque_scale += p.r.col(i).norm() * (f + f_m + f_x) + p.h.col(i).tail<3>().norm() +
                    d.h_M.col(i).tail<3>().norm() + t_x;
    const double e = (d.h_M.col(i) + d.h_I.col(i) - p.h.col(i)).cwiseAbs().maxCoeff();
    const double s = p.h.col(i).cwiseAbs().maxCoeff() + d.h_M.col(i).cwiseAbs().maxCoeff() +
                     (other_terms != nullptr ? other_terms->col(i).cwiseAbs().maxCoeff() : 0.0);
    if (!(e <= tol * s)) {
      worst_sum = std::isfinite(e / s) ? std::max(worst_sum, e / s) : HUGE_VAL;
    }
  }
  const Vector6d h_o = ObjectWrench(p.r, p.h);
  const Vector6d e_manip = ObjectWrench(p.r, d.h_M) - h_o;
  const Vector6d e_null = ObjectWrench(p.r, d.h_I);
  const auto rows_ok = [&](const Vector6d& e, double* rel_f, double* rel_t) {
    const double ef = e.head<3>().cwiseAbs().maxCoeff();
    const double et = e.tail<3>().cwiseAbs().maxCoeff();
    *rel_f = ef / force_scale;
    *rel_t = et / torque_scale;
    return ef <= tol * force_scale && et <= tol * torque_scale;
  };
  double rf = 0.0, rt = 0.0;
  if (!rows_ok(e_manip, &rf, &rt)) {
    return ::testing::AssertionFailure()
           << "G h_M != G h: force rows rel " << rf << ", torque rows rel " << rt;
  }
  if (!rows_ok(e_null, &rf, &rt)) {
    return ::testing::AssertionFailure()
           << "G h_I != 0: force rows rel " << rf << ", torque rows rel " << rt;
  }
  if (worst_sum > 0.0) {
    return ::testing::AssertionFailure() << "h_M + h_I != h: rel " << worst_sum;
  }
  if (!d.h_M.allFinite() || !d.h_I.allFinite()) {
    return ::testing::AssertionFailure() << "non-finite h_M or h_I";
  }
  return ::testing::AssertionSuccess();
}

double LargestAppliedNorm(const Problem& p) {
  double sigma = 0.0;
  for (Eigen::Index i = 0; i < p.n(); ++i) {
    const Vector3d f = p.h.col(i).head<3>();
    sigma = std::max({sigma, f.norm(), p.h.col(i).tail<3>().norm(), p.r.col(i).cross(f).norm()});
  }
  return sigma;
}

::testing::AssertionResult HasPlausibilityCertificate(const Problem& p, const Decomposition& d,
                                                      double tol) {
  const double fields[] = {d.primal_residual, d.dual_residual, d.duality_gap};
  const char* names[] = {"primal_residual", "dual_residual", "duality_gap"};
  for (int k = 0; k < 3; ++k) {
    // A solver that reports no duality gap (Ipopt) leaves it NaN; optimality is then checked
    // by CheckOptAnswer's independent bound, not here.
    if (k == 2 && std::isnan(fields[k]) && std::string(d.backend) == "ipopt") continue;
    if (!(std::abs(fields[k]) <= tol)) {
      return ::testing::AssertionFailure() << names[k] << " = " << fields[k] << " > " << tol;
    }
  }
  if (d.iterations < 0) return ::testing::AssertionFailure() << "iterations " << d.iterations;
  const double sigma = LargestAppliedNorm(p);
  const double violation = PlausibilityViolation(p.r, p.h, d.h_M);
  if (!(violation <= tol * sigma)) {
    return ::testing::AssertionFailure()
           << "outside the balls (19)-(21) by " << violation << " (sigma " << sigma << ")";
  }
  return ::testing::AssertionSuccess();
}

}  // namespace wb::testing
