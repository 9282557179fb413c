#pragma once
/// \file
/// Internal to scenes/ur5_plate: the UR5 arm's published kinematic and inertial parameters and
/// its rigid-body model (forward kinematics, geometric Jacobian, J̇ q̇, joint-space mass matrix,
/// Coriolis and gravity torques, task-space inertia) computed by the Orocos Kinematics and
/// Dynamics Library (KDL). KDL stays behind this header (pimpl).
///
/// Kinematics: the manufacturer's standard Denavit–Hartenberg table (a, d, α per joint; frame i
/// is attached to link i, joint i turns about z_{i−1}); frame 6 is the tool flange.
/// Inertia: link masses as published; the centres of mass are published in the link frames of
/// the ROS-Industrial description, whose base is turned by π about z against the DH base and
/// whose link frames differ from the DH frames. Each was mapped into its DH frame by placing
/// both descriptions at q = 0 (joint offsets 0.13585 m shoulder, −0.1197 m elbow, 0.093 m
/// wrist 2 of that description, which reproduce d_4 = 0.10915 m and the DH flange position):
///   shoulder (0, −0.02561, 0.00193), upper arm (0.2125, 0, 0.111649),
///   forearm (0.27232, 0, 0.04265), wrist 1 (0, 0.017949, 0.01634),
///   wrist 2 (0, −0.01634, 0.0018), wrist 3 (0, 0, −0.081141) m.
/// Rotational inertias are not published: each link is the usual solid cylinder of the stated
/// radius/length about its centre of mass, its axis along the link's long direction (DH y for
/// the shoulder and wrists 2, 3, x for the upper arm and forearm, z for wrist 1).

#include <array>
#include <memory>

#include "framework/core/types.hpp"

namespace wb::ur5 {

/// Number of joints.
constexpr int kJoints = 6;
/// Joint-space vector.
using JointVector = Eigen::Matrix<double, kJoints, 1>;

/// One link: DH parameters of its joint and its inertia (in DH frame i about the CoM).
struct LinkParams {
  double a_m = 0.0;                   ///< DH a_i [m]
  double d_m = 0.0;                   ///< DH d_i [m]
  double alpha_rad = 0.0;             ///< DH α_i [rad]
  double mass_kg = 0.0;               ///< link mass [kg]
  Vector3d com_m = Vector3d::Zero();  ///< centre of mass in DH frame i [m]
  int cylinder_axis = 0;              ///< axis (0 x, 1 y, 2 z of frame i) of the inertia cylinder
  double radius_m = 0.0;              ///< cylinder radius [m]
  double length_m = 0.0;              ///< cylinder length [m]
  /// Principal moments of the solid cylinder about the CoM, in frame i [kg m²].
  Vector3d PrincipalInertia() const;
};

/// The six links, joint 1 first (published UR5 values, see the file comment).
const std::array<LinkParams, kJoints>& Links();

/// Maximum joint torques [N m] (UR5 user manual): 150 for joints 1–3, 28 for 4–6.
const JointVector& TorqueLimits();

/// The model quantities at one state, in the arm's base frame (DH frame 0).
struct Kinematics {
  Matrix3d R = Matrix3d::Identity();      ///< flange rotation (frame 6 → base)
  Vector3d p = Vector3d::Zero();          ///< flange position [m]
  Matrix6d J = Matrix6d::Zero();          ///< geometric Jacobian [ṗ; ω] = J q̇ at the flange
  Vector6d jdot_qdot = Vector6d::Zero();  ///< J̇ q̇ [m/s²; rad/s²]
  Matrix6d M_q = Matrix6d::Zero();        ///< joint-space mass matrix [kg m²]
  JointVector coriolis = JointVector::Zero();  ///< C(q, q̇) q̇ [N m]
  JointVector gravity = JointVector::Zero();   ///< gravity torques g(q) [N m]
};

/// The UR5 rigid-body model from KDL [ChainFkSolverPos_recursive, ChainJntToJacSolver,
/// ChainJntToJacDotSolver (hybrid representation: base axes, flange reference point),
/// ChainDynParam].
class Model {
 public:
  /// `gravity_base` is the gravitational acceleration in the base frame [m/s²].
  explicit Model(const Vector3d& gravity_base);
  ~Model();
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  /// Every quantity at (q, q̇).
  void Compute(const JointVector& q, const JointVector& qd, Kinematics* out) const;
  /// Flange pose only: rotation and position in the base frame.
  void Flange(const JointVector& q, Matrix3d* R, Vector3d* p) const;
  /// DH frame `i` (1…6) in the base frame: rotation and origin.
  void Frame(const JointVector& q, int i, Matrix3d* R, Vector3d* p) const;
  /// Inverse kinematics of the flange pose from `seed` (Levenberg–Marquardt, KDL
  /// ChainIkSolverPos_LMA). Returns false when it did not converge to 1e-10 m / rad.
  bool InverseKinematics(const JointVector& seed, const Matrix3d& R, const Vector3d& p,
                         JointVector* q) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Task-space (operational-space) inertia at the flange, M_i(q) = (J M_q⁻¹ Jᵀ)⁻¹, in the frame
/// of J [Khatib 1987; Verginis eq. 1 with M_i the agent's inertia]. J must be non-singular.
Matrix6d TaskSpaceInertia(const Kinematics& k);

/// Yoshikawa's manipulability √det(J Jᵀ) of the geometric Jacobian (0 at a singularity).
double Manipulability(const Matrix6d& J);

}  // namespace wb::ur5
