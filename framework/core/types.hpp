#pragma once
/// \file
/// Fixed-size and stacked Eigen types used everywhere. Conventions: every vector in the
/// object frame {o} at the centre of mass, SI units, wrench h_i = [f_i; t_i] applied by effector i.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace wb {

using Vector3d = Eigen::Vector3d;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix3d = Eigen::Matrix3d;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// Effector positions r_i in {o}, one column per effector (3 × n) [Donner2018 Fig. 1].
using Positions = Eigen::Matrix<double, 3, Eigen::Dynamic>;
/// Effector wrenches h_i = [f_i; t_i], one column per effector (6 × n) [Donner2018 eq. 1].
using Wrenches = Eigen::Matrix<double, 6, Eigen::Dynamic>;
/// Per-effector 3 × 3 matrices stored side by side (3 × 3n), e.g. rotational inertias J_i.
using Matrices3 = Eigen::Matrix<double, 3, Eigen::Dynamic>;

}  // namespace wb
