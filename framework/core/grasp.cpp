#include "framework/core/grasp.hpp"

#include "framework/core/skew.hpp"

namespace wb {

Eigen::MatrixXd GraspMatrix(const Positions& r) {
  const Eigen::Index n = r.cols();
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(6, 6 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    g.block<6, 6>(0, 6 * i) = GraspBlock(r.col(i));
  }
  return g;
}

Matrix6d GraspBlock(const Vector3d& r_i) {
  Matrix6d b = Matrix6d::Identity();
  b.block<3, 3>(3, 0) = Skew(r_i);  // [Donner2018 eq. 2]
  return b;
}

Vector6d ObjectWrench(const Positions& r, const Wrenches& h) {
  Vector6d h_o = Vector6d::Zero();
  for (Eigen::Index i = 0; i < r.cols(); ++i) {
    const Vector3d f = h.col(i).head<3>();
    h_o.head<3>() += f;
    h_o.tail<3>() += r.col(i).cross(f) + h.col(i).tail<3>();  // t_o,i [Donner2018 eq. 4]
  }
  return h_o;
}

Matrix6d WeightedGraspGram(const Positions& r, const Eigen::Ref<const Eigen::VectorXd>& mass,
                           const Matrices3& rotational_inertia) {
  // G_i M_i G_iᵀ = [m I, m S(r)ᵀ; m S(r), m S(r) S(r)ᵀ + J].
  Matrix6d gram = Matrix6d::Zero();
  for (Eigen::Index i = 0; i < r.cols(); ++i) {
    const double m = mass(i);
    const Matrix3d s = Skew(r.col(i));
    gram.block<3, 3>(0, 0).diagonal().array() += m;
    gram.block<3, 3>(0, 3).noalias() += m * s.transpose();
    gram.block<3, 3>(3, 0).noalias() += m * s;
    gram.block<3, 3>(3, 3).noalias() += m * s * s.transpose();
    gram.block<3, 3>(3, 3) += rotational_inertia.block<3, 3>(0, 3 * i);
  }
  return gram;
}

Matrix6d GraspGram(const Positions& r) {
  Matrix6d gram = Matrix6d::Zero();
  for (Eigen::Index i = 0; i < r.cols(); ++i) {
    const Matrix3d s = Skew(r.col(i));
    gram.block<3, 3>(0, 3) += s.transpose();
    gram.block<3, 3>(3, 3).noalias() += s * s.transpose();
  }
  const double n = static_cast<double>(r.cols());
  gram.block<3, 3>(0, 0).diagonal().array() += n;
  gram.block<3, 3>(3, 3).diagonal().array() += n;
  gram.block<3, 3>(3, 0) = gram.block<3, 3>(0, 3).transpose();
  return gram;
}

}  // namespace wb
