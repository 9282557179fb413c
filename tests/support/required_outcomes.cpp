#include "tests/support/required_outcomes.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "framework/catalog.hpp"

namespace wb::testing {
namespace {

bool PositiveDefinite(const Matrix3d& m) {
  const Eigen::SelfAdjointEigenSolver<Matrix3d> eig(0.5 * (m + m.transpose()));
  return eig.eigenvalues().minCoeff() > 0.0;
}

bool HasPositiveInertias(const Problem& p) {
  if (!p.has_inertias()) return false;
  for (Eigen::Index i = 0; i < p.n(); ++i) {
    if (!(p.mass(i) > 0.0)) return false;
    if (!PositiveDefinite(p.rotational_inertia.block<3, 3>(0, 3 * i))) return false;
  }
  return true;
}

// a ∥ b to 1e-12 of their norms (a zero vector is parallel to everything).
bool Parallel(const Vector3d& a, const Vector3d& b) {
  return a.cross(b).norm() <= 1e-12 * a.norm() * b.norm();
}

}  // namespace

bool MustSolve(const std::string& id, const Problem& p) {
  // Every method rejects non-finite input of any field (Method::Decompose).
  if (!p.r.allFinite() || !p.h.allFinite() || p.n() < 1 || !p.mass.allFinite() ||
      !p.rotational_inertia.allFinite() || !p.commanded_acceleration.allFinite() ||
      !p.linear_velocity.allFinite() || !p.angular_velocity.allFinite()) {
    return false;
  }
  // Beyond its stated limit on n (its cost, in its catalogue entry) a method refuses.
  if (const MethodEntry* entry = FindMethod(BuiltinMethods(), id);
      entry != nullptr && p.n() > entry->info.capabilities.max_effectors) {
    return false;
  }
  if (id == "pm" || id == "pinv" || id == "nonsqueezing" || id == "virtual_linkage" ||
      id == "opt" || id == "schmidts") {
    return true;
  }
  if (id == "gm_plus") {
    const double lever = p.r.colwise().norm().maxCoeff();
    return p.r.rowwise().sum().norm() <= 1e-12 * lever;
  }
  if (id == "inertia_weighted") return HasPositiveInertias(p);
  if (id == "erhart_hirche") return HasPositiveInertias(p) && p.has_commanded_acceleration();
  if (id == "beam2d") {
    if (p.n() != 2 || p.r.col(0) == p.r.col(1)) return false;
    for (Eigen::Index i = 0; i < 2; ++i) {
      if (p.r(2, i) != 0.0 || p.h(2, i) != 0.0 || p.h(3, i) != 0.0 || p.h(4, i) != 0.0) {
        return false;
      }
    }
    return true;
  }
  if (id == "groten_1d") {
    if (p.n() != 2 || !p.h.bottomRows<3>().isZero(0.0)) return false;
    const Vector3d f1 = p.h.col(0).head<3>(), f2 = p.h.col(1).head<3>();
    const Vector3d axis = f1.norm() >= f2.norm() ? f1 : f2;
    if (axis.norm() == 0.0) return false;
    return Parallel(f1, axis) && Parallel(f2, axis) && Parallel(p.r.col(0), axis) &&
           Parallel(p.r.col(1), axis);
  }
  return false;
}

::testing::AssertionResult SolvesEveryRequiredProblem(Method& method,
                                                      const std::vector<NamedProblem>& problems) {
  std::string missing;
  int required = 0;
  for (const auto& [name, p] : problems) {
    if (!MustSolve(method.info().id, p)) continue;
    ++required;
    Decomposition d;
    const Status status = method.Decompose(p, &d);
    if (status != Status::kOk) {
      missing += "\n  " + name + ": " + StatusName(status) + " (" + d.message + ")";
    }
  }
  if (!missing.empty()) {
    return ::testing::AssertionFailure()
           << method.info().id << " did not solve required problems:" << missing;
  }
  return ::testing::AssertionSuccess() << required << " required problems solved";
}

}  // namespace wb::testing
