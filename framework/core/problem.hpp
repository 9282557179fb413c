#pragma once
/// \file
/// One decomposition problem: effector positions and applied wrenches in {o}, plus the optional
/// dynamic inputs some methods need.

#include "framework/core/types.hpp"

namespace wb {

/// A single sample to decompose. All vectors in the object frame {o} at the CoM, SI units.
///
/// `r` and `h` are required and have the same number of columns n ≥ 1. The dynamic inputs are
/// optional; a field is "present" when it has n columns (or `has_twist` is true for the twist).
struct Problem {
  Positions r;  ///< effector positions r_i [m], 3 × n [Donner2018 Fig. 1]
  Wrenches h;   ///< applied wrenches h_i = [f_i; t_i] [N; N m], 6 × n [Donner2018 eq. 1]

  Eigen::VectorXd mass;          ///< apparent translational inertias m_i [kg], n (optional)
  Matrices3 rotational_inertia;  ///< apparent rotational inertias J_i [kg m²], 3 × 3n (optional)
  Wrenches commanded_acceleration;  ///< commanded accelerations ẍ_i^d = [p̈; ω̇] [m/s²; rad/s²], 6 ×
                                    ///< n (optional)
  bool has_twist = false;  ///< whether `linear_velocity`/`angular_velocity` are set
  Vector3d linear_velocity = Vector3d::Zero();   ///< object velocity ṗ_o [m/s]
  Vector3d angular_velocity = Vector3d::Zero();  ///< object angular velocity ω_o [rad/s]

  /// Number of effectors n.
  Eigen::Index n() const { return r.cols(); }
  /// True when per-effector masses and rotational inertias are both present.
  bool has_inertias() const { return mass.size() == n() && rotational_inertia.cols() == 3 * n(); }
  /// True when commanded accelerations are present.
  bool has_commanded_acceleration() const { return commanded_acceleration.cols() == n(); }
  /// Resizes every required field to n effectors (zeros); drops nothing else.
  void Resize(Eigen::Index n_effectors) {
    r.setZero(3, n_effectors);
    h.setZero(6, n_effectors);
  }
};

}  // namespace wb
