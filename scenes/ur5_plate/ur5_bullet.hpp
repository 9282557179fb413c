#pragma once
/// \file
/// Internal to scenes/ur5_plate: UR5 arms as Bullet Featherstone multibodies (btMultiBody,
/// revolute joints, fixed base) in a double-precision btMultiBodyDynamicsWorld with a fixed
/// step, rigidly welded to a rigid body by btMultiBodyFixedConstraint whose solved impulses are
/// the flange force/torque sensors. Never include this from a public header (Bullet stays
/// behind scene .cpp files and internal headers).

#include <memory>
#include <vector>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Woverloaded-virtual"
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyFixedConstraint.h>
#pragma GCC diagnostic pop

#include "scenes/bullet/bullet_world.hpp"
#include "scenes/ur5_plate/ur5_model.hpp"

namespace wb::ur5 {

/// A multibody world holding UR5 arms and rigid bodies.
class ArmWorld {
 public:
  /// Fixed step `dt_s`, gravity in the world, sequential-impulse iterations per step.
  ArmWorld(double dt_s, const Vector3d& gravity, int solver_iterations);
  ~ArmWorld();
  ArmWorld(const ArmWorld&) = delete;
  ArmWorld& operator=(const ArmWorld&) = delete;

  /// Adds a UR5 with its base (DH frame 0) at (R_base, p_base) in the world and joint angles
  /// q0 at rest. Each link is a body whose frame is its DH frame moved to its CoM (the cylinder
  /// inertias are diagonal there); joint i turns about z_{i−1}. No joint damping, no joint
  /// limits, no collisions. Returns the arm's index.
  int AddArm(const Matrix3d& R_base, const Vector3d& p_base, const JointVector& q0);
  /// Adds a rigid body without collisions.
  btRigidBody* AddBody(double mass_kg, const Vector3d& principal_inertia, const Matrix3d& R,
                       const Vector3d& p);
  /// Welds arm `arm`'s flange to `body` at the point `r_body` of the body's frame (where the
  /// flange is now), keeping the current relative orientation. Returns the weld's index.
  int Weld(int arm, btRigidBody* body, const Vector3d& r_body);

  /// Joint angles and rates of an arm.
  JointVector q(int arm) const;
  JointVector qd(int arm) const;  ///< see q()
  /// Joint torques for the coming step (cleared by Bullet after each step).
  void SetTorques(int arm, const JointVector& tau);
  /// World pose of DH frame i (1…6) of an arm as Bullet has it (link frame moved back from
  /// the CoM to the DH origin).
  void LinkFrame(int arm, int i, Matrix3d* R, Vector3d* p) const;
  /// The arm's joint-space inverse mass matrix M_q⁻¹ at its current state, column by column
  /// from btMultiBody::calcAccelerationDeltasMultiDof (valid after a step or Prepare()).
  Matrix6d InverseMassMatrix(int arm);

  /// The wrench [f; t] (world axes; t the pure torque about the weld point) that weld `w`
  /// applied to the body during the last step: −Σ λ_j n_j / dt over the constraint's rows
  /// (Bullet applies +λ n to the arm's link and −λ n to the body), with the row directions of
  /// the step's start (world x, y, z; the columns of R_link · frameInA).
  Vector6d WeldWrenchOnBody(int w) const;
  /// The worst position error of any weld [m] (the solver's drift).
  double WeldPositionError(int w) const;

  /// Advances one fixed step.
  void Step();
  /// The underlying world.
  btMultiBodyDynamicsWorld& world() { return *world_; }
  /// Arm `arm`'s multibody.
  btMultiBody& arm(int arm) { return *arms_[static_cast<std::size_t>(arm)]; }

 private:
  double dt_;
  std::unique_ptr<btDefaultCollisionConfiguration> collision_configuration_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<btMultiBodyConstraintSolver> solver_;
  std::unique_ptr<btMultiBodyDynamicsWorld> world_;
  std::vector<std::unique_ptr<btMultiBody>> arms_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btDefaultMotionState>> motion_states_;
  std::vector<std::unique_ptr<btRigidBody>> bodies_;
  struct WeldInfo {
    std::unique_ptr<btMultiBodyFixedConstraint> constraint;
    int arm = 0;
    btRigidBody* body = nullptr;
    Vector3d r_body = Vector3d::Zero();
    Matrix3d frame_a_world = Matrix3d::Identity();  // angular row directions of the last step
  };
  std::vector<WeldInfo> welds_;
  btAlignedObjectArray<btScalar> scratch_r_;
  btAlignedObjectArray<btVector3> scratch_v_;
  btAlignedObjectArray<btMatrix3x3> scratch_m_;
};

}  // namespace wb::ur5
