#include "methods/virtual_linkage/virtual_linkage.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

#include "framework/core/grasp.hpp"

namespace wb {
namespace {

/// Relative rank threshold (see the header): eigenvalues of K below this fraction of trace(K),
/// and pivots of E (of E Eᵀ for many effectors) below this fraction of the largest, count as zero.
constexpr double kRankTolerance = 1e-10;
/// Positions closer than this fraction of their magnitude cannot be told apart in double
/// precision once the centroid is subtracted: ρ_i = r_i − c carries a rounding error of a few
/// n·ε·max‖r_i‖ (ε = 2.2e-16), so lever arms below 1e-12 max‖r_i‖ are noise, not geometry.
constexpr double kPositionResolution = 1e-12;
/// From this many effectors on, the links outnumber the 3n force coordinates by far and the
/// minimum-norm tensions come from the 3n × 3n matrix E Eᵀ instead of E (3n × n(n−1)/2).
constexpr Eigen::Index kGramRouteEffectors = 8;

/// Pseudo-inverse of the symmetric 3 × 3 lever matrix K and its null-space projector.
struct LeverSolver {
  Matrix3d k_pinv = Matrix3d::Zero();
  Matrix3d null_projector = Matrix3d::Identity();
  int rank = 0;
};

/// K = Σ (‖ρ_i‖² I − ρ_i ρ_iᵀ) of the centred positions ρ; eigenvalues count when they exceed
/// kRankTolerance trace(K) and the rounding noise n (kPositionResolution · max‖r_i‖)² of ρ.
LeverSolver MakeLeverSolver(const Positions& rho, double position_magnitude) {
  Matrix3d k = Matrix3d::Zero();
  for (Eigen::Index i = 0; i < rho.cols(); ++i) {
    const Vector3d q = rho.col(i);
    k += q.squaredNorm() * Matrix3d::Identity() - q * q.transpose();
  }
  LeverSolver s;
  const double noise = static_cast<double>(rho.cols()) *
                       (kPositionResolution * position_magnitude) *
                       (kPositionResolution * position_magnitude);
  const double threshold = std::max(kRankTolerance * k.trace(), noise);
  if (!(k.trace() > threshold)) return s;
  const Eigen::SelfAdjointEigenSolver<Matrix3d> es(k);
  for (int j = 0; j < 3; ++j) {
    const Vector3d v = es.eigenvectors().col(j);
    if (es.eigenvalues()(j) > threshold) {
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
  info.capabilities.cost =
      "O(n^2) memory (n(n-1)/2 links, the 3n x 3n matrix E E^T) and O(n^3) time (its "
      "factorisation)";
  info.capabilities.max_effectors = 300;
  info.capabilities.limit_note =
      "measured 0.6 s and 27 MB at n = 300, 1.7 s at n = 400, 1.3 GB and over 3 minutes at n = "
      "3000";
  info.id = "virtual_linkage";
  info.display_name = "Virtual linkage (Williams & Khatib)";
  info.citation = "Williams & Khatib 1993; Donner2018 Sec. II-B, V-B";
  info.summary =
      "minimum-norm forces-only manipulation part; F_I from the link tensions, T_I from the "
      "applied moments (Williams & Khatib's internal wrench); eq. 28 of h - h_M as "
      "F_I_nullspace, T_I_nullspace";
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
  const bool gram = n >= kGramRouteEffectors;
  links_.setZero(gram ? 0 : 3 * n, gram ? 0 : pairs);
  gram_.setZero(gram ? 3 * n : 0, gram ? 3 * n : 0);
  f_null_.setZero(3 * n);
  y_.setZero(gram ? 3 * n : 0);
  tension_.setZero(pairs);
  tension_force_.setZero(3 * n);
  cod_ = gram ? Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(3 * n, 3 * n)
              : Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(3 * n, pairs);
  cod_.setThreshold(kRankTolerance);
}

namespace {

/// The longest distance between two effectors [m].
double MaxLinkLength(const Positions& r) {
  double max_length = 0.0;
  for (Eigen::Index i = 0; i < r.cols(); ++i) {
    for (Eigen::Index j = i + 1; j < r.cols(); ++j) {
      max_length = std::max(max_length, (r.col(i) - r.col(j)).norm());
    }
  }
  return max_length;
}

/// The auxiliary output (order documented in StaticInfo): for n = 2 the tension, the twisting
/// moment and the bending moments; else the tensions and the fit's residual.
void SetAuxiliary(const Problem& p, const Eigen::VectorXd& tension, double max_length,
                  double residual, Decomposition* out) {
  if (p.n() == 2) {
    out->auxiliary.resize(8);
    out->auxiliary(0) = tension(0);
    const Vector3d e =
        max_length > 0.0 ? Vector3d((p.r.col(1) - p.r.col(0)) / max_length) : Vector3d::Zero();
    const Vector3d t_0 = p.h.col(0).tail<3>();
    const Vector3d t_1 = p.h.col(1).tail<3>();
    out->auxiliary(1) = 0.5 * (t_0 - t_1).dot(e);
    out->auxiliary.segment<3>(2) = t_0 - t_0.dot(e) * e;
    out->auxiliary.segment<3>(5) = t_1 - t_1.dot(e) * e;
  } else {
    out->auxiliary.resize(tension.size() + 1);
    out->auxiliary.head(tension.size()) = tension;
    out->auxiliary(tension.size()) = residual;
  }
}

/// Degeneracies: the answer is well defined; the message says what happened.
void SetDegeneracyMessage(Eigen::Index n, int lever_rank, Eigen::Index link_rank,
                          bool coincident_pair, Decomposition* out) {
  const Eigen::Index internal_dim = 3 * n - (3 + lever_rank);  // dim null(G_f)
  if (lever_rank == 0) {
    out->message.assign(
        "virtual_linkage: effectors coincide (no lever arms): the resultant moment is shared "
        "equally as manipulation moments and links between coincident effectors carry no "
        "tension");
  } else if (n >= 3 && lever_rank == 2) {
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

}  // namespace

VirtualLinkageMethod::TensionFit VirtualLinkageMethod::FitTensions(const Positions& r) {
  const Eigen::Index n = r.cols();
  TensionFit fit;
  fit.max_length = MaxLinkLength(r);
  const double max_length = fit.max_length;
  // Unit direction of link (i, j), zero when the effectors coincide (no tension).
  const auto link = [&](Eigen::Index i, Eigen::Index j) -> Vector3d {
    const Vector3d d = r.col(i) - r.col(j);
    const double length = d.norm();
    if (!(length > kRankTolerance * max_length)) {
      fit.coincident_pair = true;
      return Vector3d::Zero();
    }
    return d / length;
  };
  if (!(max_length > 0.0)) {
    fit.coincident_pair = true;
    tension_.setZero();
    fit.residual = f_null_.norm();
  } else if (n < kGramRouteEffectors) {
    FitTensionsByLinks(n, link, &fit);
  } else {
    FitTensionsByGram(n, link, &fit);
  }
  // The forces f_τ,i = Σ_j τ_ij e_ij of the link tensions.
  tension_force_.setZero();
  if (max_length > 0.0) {
    Eigen::Index k = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index j = i + 1; j < n; ++j, ++k) {
        const Vector3d e = link(i, j);
        tension_force_.segment<3>(3 * i) += tension_(k) * e;
        tension_force_.segment<3>(3 * j) -= tension_(k) * e;
      }
    }
  }
  return fit;
}

template <class Link>
void VirtualLinkageMethod::FitTensionsByLinks(Eigen::Index n, const Link& link, TensionFit* fit) {
  links_.setZero();
  Eigen::Index k = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i + 1; j < n; ++j, ++k) {
      const Vector3d e = link(i, j);
      links_.block<3, 1>(3 * i, k) = e;
      links_.block<3, 1>(3 * j, k) = -e;
    }
  }
  cod_.compute(links_);
  fit->link_rank = cod_.rank();
  tension_ = cod_.solve(f_null_);
  fit->residual = (links_ * tension_ - f_null_).norm();
}

template <class Link>
void VirtualLinkageMethod::FitTensionsByGram(Eigen::Index n, const Link& link, TensionFit* fit) {
  // Many links: E⁺ = Eᵀ (E Eᵀ)⁺, so τ = Eᵀ y with y the minimum-norm least-squares solution of
  // (E Eᵀ) y = f_null. E Eᵀ (3n × 3n) is assembled link by link without forming E, O(n²),
  // and factorised in O(n³) instead of O(n⁴) for E. Its pivots are squares of E's singular
  // values, so the 1e-10 threshold resolves those down to 1e-5 of the largest — the
  // resolution of K's test above (also a square of lengths).
  gram_.setZero();
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i + 1; j < n; ++j) {
      const Vector3d e = link(i, j);
      const Matrix3d ee = e * e.transpose();
      gram_.block<3, 3>(3 * i, 3 * i) += ee;
      gram_.block<3, 3>(3 * j, 3 * j) += ee;
      gram_.block<3, 3>(3 * i, 3 * j) -= ee;
      gram_.block<3, 3>(3 * j, 3 * i) -= ee;
    }
  }
  cod_.compute(gram_);
  fit->link_rank = cod_.rank();
  y_ = cod_.solve(f_null_);
  Eigen::VectorXd& reproduced = y_;  // reused for E τ once τ is known
  Eigen::Index k = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i + 1; j < n; ++j, ++k) {
      const Vector3d e = link(i, j);
      tension_(k) = e.dot(y_.segment<3>(3 * i) - y_.segment<3>(3 * j));
    }
  }
  reproduced = -f_null_;
  k = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i + 1; j < n; ++j, ++k) {
      const Vector3d e = link(i, j);
      reproduced.segment<3>(3 * i) += tension_(k) * e;
      reproduced.segment<3>(3 * j) -= tension_(k) * e;
    }
  }
  fit->residual = reproduced.norm();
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
  const LeverSolver lever = MakeLeverSolver(rho, p.r.colwise().norm().maxCoeff());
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
  const TensionFit fit = FitTensions(p.r);

  // Williams & Khatib's internal wrench: forces f_τ,i = Σ_j τ_ij e_ij of the link tensions and
  // the applied moments the locked spherical joints hold, t_i − t_M,i (all of t_i except the
  // moments about null(K), which no force can produce and which are manipulation moments).
  // F_I, T_I are eq. 28 of it [Donner2018 Sec. V-B: F_I = |axial force at the beam centre|,
  // F_I = 0 in pure rotation, applied z torques internal].
  double own_f = 0.0;
  double own_t = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Vector3d f_tau = tension_force_.segment<3>(3 * i);
    const Vector3d t_internal = p.h.col(i).tail<3>() - t_shared;
    own_f += f_tau.norm();
    own_t += (p.r.col(i).cross(f_tau) + t_internal).norm();  // t_o,I,i [Donner2018 eq. 4]
  }
  out->has_own_disagreement = true;
  out->own_F_I = 0.5 * own_f;  // [Donner2018 eq. 28]
  out->own_T_I = 0.5 * own_t;

  SetAuxiliary(p, tension_, fit.max_length, fit.residual, out);
  SetDegeneracyMessage(n, lever.rank, fit.link_rank, fit.coincident_pair, out);
}

}  // namespace wb
