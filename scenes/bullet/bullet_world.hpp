#pragma once
/// \file
/// Internal to scenes/: an RAII owner of a double-precision Bullet world, Eigen <-> Bullet
/// conversions, a wrench sensor read from constraint feedback, and a nonholonomic wheel
/// constraint. Never include this from a public scene header (ARCHITECTURE.md "Shape of the
/// code": Bullet headers never appear in a public header).

#include <memory>
#include <vector>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wpedantic"
#include <btBulletDynamicsCommon.h>
#pragma GCC diagnostic pop

#include "framework/core/types.hpp"

namespace wb::bullet {

static_assert(sizeof(btScalar) == sizeof(double),
              "WrenchBench needs Bullet in double precision (pkg-config bullet-float64)");

/// Eigen -> Bullet vector.
inline btVector3 ToBt(const Vector3d& v) { return {v.x(), v.y(), v.z()}; }
/// Bullet -> Eigen vector.
inline Vector3d ToEigen(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
/// Bullet -> Eigen rotation matrix.
inline Matrix3d ToEigen(const btMatrix3x3& m) {
  Matrix3d out;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out(i, j) = m[i][j];
  }
  return out;
}
/// Eigen -> Bullet rotation matrix.
inline btMatrix3x3 ToBtBasis(const Matrix3d& m) {
  return {m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2), m(2, 0), m(2, 1), m(2, 2)};
}

/// Settings of a world. Defaults: 1 ms step, gravity −9.81 m/s² along world z (set explicitly:
/// Bullet's default is −10 along y), 100 solver iterations, no solver randomisation.
struct WorldSettings {
  double dt_s = 0.001;                         ///< fixed step [s]
  Vector3d gravity_m_per_s2{0.0, 0.0, -9.81};  ///< gravity [m/s²]
  int solver_iterations = 100;                 ///< sequential-impulse iterations
  double joint_erp = 0.2;                      ///< drift correction of joints
};

/// Description of a rigid body to add.
struct BodySpec {
  double mass_kg = 1.0;                            ///< mass [kg]; 0 makes a static body
  Vector3d principal_inertia_kgm2{1.0, 1.0, 1.0};  ///< diagonal inertia in the body frame [kg m²]
  Vector3d position_m = Vector3d::Zero();          ///< CoM position in the world [m]
  Matrix3d rotation = Matrix3d::Identity();        ///< body frame -> world
  Vector3d box_half_extents_m = Vector3d::Zero();  ///< collision box; zero: no collisions
  double sphere_radius_m = 0.0;                    ///< collision sphere instead (when > 0)
  double cylinder_radius_m = 0.0;       ///< collision cylinder about body z instead (when > 0)
  double cylinder_half_height_m = 0.0;  ///< half height of that cylinder [m]
  bool rotates = true;                  ///< false: angular factor 0 (a non-rotating body)
  double friction = 0.0;                ///< Coulomb friction coefficient
  bool planar = false;  ///< restrict to translation in world x-y and rotation about world z
};

/// Owns a btDiscreteDynamicsWorld and everything added to it; steps at a fixed dt with
/// deterministic single-threaded solving. Bodies never sleep (Bullet ignores forces on
/// sleeping bodies).
class World {
 public:
  /// Creates an empty world.
  explicit World(const WorldSettings& settings);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Adds a body; the world owns it. Bodies without a collision box never collide.
  btRigidBody* AddBody(const BodySpec& spec);
  /// Adds a constraint; the world owns it. With `feedback`, joint feedback is enabled and
  /// the returned constraint's getJointFeedback() holds the last step's wrench.
  btTypedConstraint* AddConstraint(std::unique_ptr<btTypedConstraint> constraint, bool feedback,
                                   bool disable_collisions_between_linked = true);
  /// Advances by exactly one fixed step dt_s.
  void Step();
  /// The fixed step [s].
  double dt() const { return settings_.dt_s; }
  /// The underlying world (for scenes in scenes/).
  btDiscreteDynamicsWorld& world() { return *world_; }

 private:
  WorldSettings settings_;
  std::unique_ptr<btDefaultCollisionConfiguration> collision_configuration_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver_;
  std::unique_ptr<btDiscreteDynamicsWorld> world_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btDefaultMotionState>> motion_states_;
  std::vector<std::unique_ptr<btRigidBody>> bodies_;
  std::vector<std::unique_ptr<btTypedConstraint>> constraints_;
  std::vector<std::unique_ptr<btJointFeedback>> feedbacks_;
};

/// Which of the six relative degrees of freedom a coupling locks (and therefore transmits
/// wrench along): linear x, y, z, angular x, y, z, in the object frame.
struct CouplingMask {
  bool linear[3] = {true, true, true};   ///< locked translations
  bool angular[3] = {true, true, true};  ///< locked rotations
};

/// Rigidly (or partly, by `mask`) attaches `effector` to `object` with a
/// btGeneric6DofSpring2Constraint whose frame sits at `r_o` in the object frame {o} and at the
/// effector's CoM; its feedback is the effector's force/torque sensor. The effector's current
/// pose must already be the attached pose.
btTypedConstraint* AttachEffector(World* world, btRigidBody* object, btRigidBody* effector,
                                  const Vector3d& r_o, const CouplingMask& mask);

/// The wrench h_i = [f_i; t_i] that a sensing constraint applied to `object` during the last
/// step, expressed in {o} at the attachment point `r_o` (t_i is the pure torque about r_i,
/// i.e. the measured object torque about the CoM minus r_i × f_i). Bullet reports feedback in
/// world axes at the pose the step was solved at, so `R_solve` must be the object's rotation
/// ({o} -> world) at the start of that step. `object_is_a` says whether the object is body A.
Vector6d SensedWrench(const btTypedConstraint& constraint, const Matrix3d& R_solve,
                      const Vector3d& r_o, bool object_is_a = true);

/// Object pose and twist in the form the Problem needs.
struct BodyState {
  Vector3d position_m;        ///< CoM in the world [m]
  Matrix3d rotation;          ///< {o} -> world
  Vector3d linear_velocity;   ///< CoM velocity in {o} [m/s]
  Vector3d angular_velocity;  ///< angular velocity in {o} [rad/s]
};

/// Reads position, rotation and the twist expressed in the body frame.
BodyState ReadState(const btRigidBody& body);

/// A nonholonomic wheel: a velocity-level constraint (one row) that removes the velocity of
/// `body`'s CoM along the body-fixed `lateral_axis_o`. The row uses the orientation the body
/// will have at the end of the step (predicted from `SetPredictedAngularVelocity`), so the
/// lateral speed in {o} after the step is zero up to the prediction error.
class NonholonomicWheel final : public btTypedConstraint {
 public:
  /// Constrains `body` against the fixed world.
  NonholonomicWheel(btRigidBody& body, const Vector3d& lateral_axis_o);
  /// The angular velocity [rad/s, world] expected at the end of the coming step.
  void SetPredictedAngularVelocity(const Vector3d& omega_world) { omega_ = ToBt(omega_world); }

  void getInfo1(btConstraintInfo1* info) override;
  void getInfo2(btConstraintInfo2* info) override;
  void setParam(int num, btScalar value, int axis) override;
  btScalar getParam(int num, int axis) const override;

 private:
  btVector3 axis_o_;
  btVector3 omega_{0, 0, 0};
};

}  // namespace wb::bullet
