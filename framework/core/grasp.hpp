#pragma once
/// \file
/// The grasp matrix G = [I 0 … I 0; S(r_1) I … S(r_n) I] [Donner2018 eq. 2] and the O(n)
/// products the methods need, so that no method ever forms the dense 6 × 6n matrix.

#include "framework/core/types.hpp"

namespace wb {

/// Dense grasp matrix G ∈ R^{6×6n} [Donner2018 eq. 2]. For tests and small studies only:
/// methods use the O(n) products below.
Eigen::MatrixXd GraspMatrix(const Positions& r);

/// Resultant object wrench h_o = G h = [Σ f_i; Σ (r_i × f_i + t_i)] [Donner2018 eq. 1].
Vector6d ObjectWrench(const Positions& r, const Wrenches& h);

/// Block of G for effector i: G_i = [I 0; S(r_i) I].
Matrix6d GraspBlock(const Vector3d& r_i);

/// Weighted Gram matrix Σ G_i M_i G_iᵀ with M_i = diag(m_i I, J_i) (6 × 6). With m_i = 1 and
/// J_i = I it is G Gᵀ [Erhart2015 eq. 21]; with the effectors' inertias it is G M Gᵀ
/// [Verginis Remark 1].
Matrix6d WeightedGraspGram(const Positions& r, const Eigen::Ref<const Eigen::VectorXd>& mass,
                           const Matrices3& rotational_inertia);

/// Unweighted G Gᵀ [Erhart2015 eq. 21].
Matrix6d GraspGram(const Positions& r);

/// Writes G_iᵀ λ = [λ_f + S(r_i)ᵀ λ_t; λ_t] = [λ_f − r_i × λ_t; λ_t] for effector i.
inline Vector6d GraspBlockTransposeTimes(const Vector3d& r_i, const Vector6d& lambda) {
  Vector6d out;
  out.head<3>() = lambda.head<3>() - r_i.cross(lambda.tail<3>());
  out.tail<3>() = lambda.tail<3>();
  return out;
}

}  // namespace wb
