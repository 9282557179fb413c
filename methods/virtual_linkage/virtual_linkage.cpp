#include "methods/virtual_linkage/virtual_linkage.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

#include "framework/core/grasp.hpp"

namespace wb {
namespace {

/// Relative rank threshold (see the header): eigenvalues of K below this fraction of trace(K),
/// and pivots of E below this fraction of the largest, count as zero.
constexpr double kRankTolerance = 1e-10;

/// Pseudo-inverse of the symmetric 3 × 3 lever matrix K and its null-space projector.
struct LeverSolver {
  Matrix3d k_pinv = Matrix3d::Zero();
  Matrix3d null_projector = Matrix3d::Identity();
  int rank = 0;
};

LeverSolver MakeLeverSolver(const Positions& rho) {
  Matrix3d k = Matrix3d::Zero();
  for (Eigen::Index i = 0; i < rho.cols(); ++i) {
    const Vector3d q = rho.col(i);
    k += q.squaredNorm() * Matrix3d::Identity() - q * q.transpose();
  }
  LeverSolver s;
  const double trace = k.trace();
  if (!(trace > 0.0)) return s;
  const Eigen::SelfAdjointEigenSolver<Matrix3d> es(k);
  for (int j = 0; j < 3; ++j) {
    const Vector3d v = es.eigenvectors().col(j);
    if (es.eigenvalues()(j) > kRankTolerance * trace) {
      s.k_pinv += v * v.transpose() / es.eigenvalues()(j);
      s.null_projector -= v * v.transpose();
      ++s.rank;
    }
  }
  return s;
}

}  // namespace

MethodInfo VirtualLinkageMethod::StaticInfo() {
  MethodInfo info;
  info.id = "virtual_linkage";
  info.display_name = "Virtual linkage (Williams & Khatib)";
  info.citation = "Williams & Khatib 1993; Donner2018 Sec. II-B, V-B";
  info.summary =
      "minimum-norm forces-only manipulation part; internal = link tensions, all applied moments "
      "and the forces compensating them";
  info.capabilities.allocation_free = false;  // dense least squares for the tensions
  info.invariance_note =
      "invariant under rotation and relabelling (tensions follow the pair order); discontinuous "
      "at collinear/coplanar/coincident effectors, where the linkage is singular (message says "
      "which); h_I is generally not physically plausible (19)-(21) [Donner2018 Sec. II-B]";
  info.auxiliary =
      "n>=3: link tensions tau_ij [N] (tension > 0) for pairs (0,1),(0,2),...,(n-2,n-1), then the "
      "norm of the internal forces no tension set reproduces [N] (0 unless collinear/coplanar); "
      "n=2: [tau_01 N, twist N m, bending moment b_0 (3) N m, bending moment b_1 (3) N m]";
  return info;
}

void VirtualLinkageMethod::DoPrepare(Eigen::Index n) {
  const Eigen::Index pairs = n * (n - 1) / 2;
  links_.setZero(3 * n, pairs);
  f_null_.setZero(3 * n);
  tension_.setZero(pairs);
  cod_ = Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(3 * n, pairs);
  cod_.setThreshold(kRankTolerance);
}

void VirtualLinkageMethod::DoDecompose(const Problem& p, Decomposition* out) {
  const Eigen::Index n = p.n();
  if (n == 1) {  // G is invertible: nothing can be internal.
    out->h_M = p.h;
    out->auxiliary.resize(0);
    return;
  }
  const Vector3d c = p.r.rowwise().mean();
  const Positions rho = p.r.colwise() - c;
  const LeverSolver lever = MakeLeverSolver(rho);
  const Vector6d h_o = ObjectWrench(p.r, p.h);
  const Vector3d f_o = h_o.head<3>();
  const Vector3d t_c = h_o.tail<3>() - c.cross(f_o);  // resultant moment about c

  // Step 1: minimum-norm forces-only distribution; moments only along null(K) (n = 2, collinear,
  // coincident), shared equally [Williams & Khatib resultant forces, zero internal forces].
  const Vector3d lambda = lever.k_pinv * t_c;
  const Vector3d t_shared = lever.null_projector * t_c / static_cast<double>(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    out->h_M.col(i).head<3>() = f_o / static_cast<double>(n) + lambda.cross(rho.col(i));
    out->h_M.col(i).tail<3>() = t_shared;
  }

  // Step 2: null-space part of the applied forces, f_null = (I − G_f† G_f) f.
  Vector3d f_mean = Vector3d::Zero();
  Vector3d m_f = Vector3d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    f_mean += p.h.col(i).head<3>();
    m_f += rho.col(i).cross(p.h.col(i).head<3>());
  }
  f_mean /= static_cast<double>(n);
  const Vector3d mu = lever.k_pinv * m_f;
  for (Eigen::Index i = 0; i < n; ++i) {
    f_null_.segment<3>(3 * i) = p.h.col(i).head<3>() - f_mean - mu.cross(rho.col(i));
  }

  // Step 3: link directions and tensions τ = E⁺ f_null.
  double max_length = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i + 1; j < n; ++j) {
      max_length = std::max(max_length, (p.r.col(i) - p.r.col(j)).norm());
    }
  }
  links_.setZero();
  bool coincident_pair = false;
  Eigen::Index k = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i + 1; j < n; ++j, ++k) {
      const Vector3d d = p.r.col(i) - p.r.col(j);
      const double length = d.norm();
      if (!(length > kRankTolerance * max_length)) {
        coincident_pair = true;
        continue;
      }
      links_.block<3, 1>(3 * i, k) = d / length;
      links_.block<3, 1>(3 * j, k) = -d / length;
    }
  }
  Eigen::Index link_rank = 0;
  double residual = 0.0;
  if (max_length > 0.0) {
    cod_.compute(links_);
    link_rank = cod_.rank();
    tension_ = cod_.solve(f_null_);
    residual = (links_ * tension_ - f_null_).norm();
  } else {
    tension_.setZero();
    residual = f_null_.norm();
  }

  // Auxiliary output (order documented in StaticInfo).
  if (n == 2) {
    out->auxiliary.resize(8);
    out->auxiliary(0) = tension_(0);
    const Vector3d e = max_length > 0.0 ? Vector3d((p.r.col(1) - p.r.col(0)) / max_length)
                                        : Vector3d::Zero();
    const Vector3d t_0 = p.h.col(0).tail<3>();
    const Vector3d t_1 = p.h.col(1).tail<3>();
    out->auxiliary(1) = 0.5 * (t_0 - t_1).dot(e);
    out->auxiliary.segment<3>(2) = t_0 - t_0.dot(e) * e;
    out->auxiliary.segment<3>(5) = t_1 - t_1.dot(e) * e;
  } else {
    out->auxiliary.resize(tension_.size() + 1);
    out->auxiliary.head(tension_.size()) = tension_;
    out->auxiliary(tension_.size()) = residual;
  }

  // Degeneracies: answer above is well defined; say what happened.
  const Eigen::Index internal_dim = 3 * n - (3 + lever.rank);  // dim null(G_f)
  if (lever.rank == 0) {
    out->message.assign(
        "virtual_linkage: effectors coincide (no lever arms): the resultant moment is shared "
        "equally as manipulation moments and links between coincident effectors carry no "
        "tension");
  } else if (n >= 3 && lever.rank == 2) {
    out->message.assign(
        "virtual_linkage: effectors collinear, the classic linkage is singular: the moment about "
        "the line is shared equally as manipulation moments and the bending internal forces are "
        "not link tensions (tensions are the least-squares fit; residual is the last auxiliary "
        "entry)");
  } else if (link_rank < internal_dim || coincident_pair) {
    out->message.assign(
        "virtual_linkage: effectors coplanar (or two coincide), link tensions do not span the "
        "internal forces: out-of-plane internal forces are not tensions (tensions are the "
        "least-squares fit; residual is the last auxiliary entry)");
  }
}

}  // namespace wb
