#pragma once
/// \file
/// Internal to scenes/ur5_plate: the plate's desired motion [Verginis Sec. IV] and where the
/// four arms stand (shared by the scene and its tests).

#include <array>

#include "scenes/ur5_plate/ur5_model.hpp"

namespace wb::ur5plate {

/// Desired plate motion at time t, world axes.
struct Desired {
  Vector3d p = Vector3d::Zero();      ///< p_d [m]
  Vector3d v = Vector3d::Zero();      ///< ṗ_d [m/s]
  Vector3d a = Vector3d::Zero();      ///< p̈_d [m/s²]
  Matrix3d R = Matrix3d::Identity();  ///< R_d
  Vector3d w = Vector3d::Zero();      ///< ω_d, Ṙ_d = S(ω_d) R_d [rad/s]
  Vector3d w_dot = Vector3d::Zero();  ///< ω̇_d [rad/s²]
};

/// p_d(t) = [−0.225 + 0.1 sin t, −0.712 + 0.1 cos t, 0.16 + 0.1 sin t] m, η_d(t) =
/// [0.1 sin t, 0.1 sin 0.5t, 0.1 sin t] rad, R_d = R_z(ψ) R_y(θ) R_x(φ) [Verginis Sec. IV];
/// ω_d and ω̇_d by central differences of R_d (errors O(h²) ≈ 1e-10).
Desired DesiredMotion(double t);

/// x_o(0) = [−0.225, −0.612, 0.161] m, identity orientation [Verginis Sec. IV].
Vector3d InitialPosition();

/// Grasp points, arm bases and initial joint angles.
struct Layout {
  Positions r_o;                         ///< grasp points in {o} (3 × 4)
  std::array<Matrix3d, 4> R_base{};      ///< base rotations (about world z)
  std::array<Vector3d, 4> p_base{};      ///< base origins in the world [m]
  std::array<ur5::JointVector, 4> q0{};  ///< joint angles holding the plate at x_o(0)
  std::array<Matrix3d, 4> R_flange_o{};  ///< flange rotation in {o} (fixed by the weld)
};

/// Grasp points r = (±0.15, 0, 0), (0, ±0.15, 0) m; arm i's base `distance` outside r_i along
/// the outward edge normal d_i, `height` above the trajectory centre, its x axis along d_i
/// (the UR5 reaches along its base's −x at q_1 = 0); flange z axis −d_i (into the plate),
/// x axis world up; q0 by inverse kinematics from the elbow-up seed
/// (0, −1.2, 1.5, −0.3, π/2, 0). Throws std::runtime_error when the pose is unreachable.
Layout MakeLayout(const ur5::Model& model, double distance, double height);

/// Joint angles of arm i holding the plate at pose (R, p), by inverse kinematics from `seed`;
/// false when unreachable.
bool PlateIk(const ur5::Model& model, const Layout& layout, int i, const Matrix3d& R,
             const Vector3d& p, const ur5::JointVector& seed, ur5::JointVector* q);

}  // namespace wb::ur5plate
