/// \file
/// UR5 arms as Bullet multibodies (see ur5_bullet.hpp).

#include "scenes/ur5_plate/ur5_bullet.hpp"

#include <cmath>
#include <stdexcept>

namespace wb::ur5 {

using bullet::ToBt;
using bullet::ToBtBasis;
using bullet::ToEigen;

namespace {

btQuaternion ToBtQuaternion(const Matrix3d& R) {
  btQuaternion q;
  ToBtBasis(R).getRotation(q);
  return q;
}

Matrix3d RotX(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitX()).toRotationMatrix(); }

}  // namespace

ArmWorld::ArmWorld(double dt_s, const Vector3d& gravity, int solver_iterations) : dt_(dt_s) {
  if (!(dt_s > 0.0)) throw std::invalid_argument("ArmWorld: dt_s must be > 0");
  collision_configuration_ = std::make_unique<btDefaultCollisionConfiguration>();
  dispatcher_ = std::make_unique<btCollisionDispatcher>(collision_configuration_.get());
  broadphase_ = std::make_unique<btDbvtBroadphase>();
  solver_ = std::make_unique<btMultiBodyConstraintSolver>();
  world_ = std::make_unique<btMultiBodyDynamicsWorld>(
      dispatcher_.get(), broadphase_.get(), solver_.get(), collision_configuration_.get());
  world_->setGravity(ToBt(gravity));
  btContactSolverInfo& info = world_->getSolverInfo();
  info.m_numIterations = solver_iterations;
  info.m_solverMode &= ~SOLVER_RANDMIZE_ORDER;
  info.m_leastSquaresResidualThreshold = 0.0;
  // Islands stay split (Bullet's default): with splitting off, btMultiBodyDynamicsWorld passes
  // the rigid-constraint count as the multibody-constraint count and solves no weld. The arms
  // have no colliders, so each weld joins the plate's island.
}

ArmWorld::~ArmWorld() {
  for (auto& w : welds_) world_->removeMultiBodyConstraint(w.constraint.get());
  for (auto& b : bodies_) world_->removeRigidBody(b.get());
  for (auto& a : arms_) world_->removeMultiBody(a.get());
}

int ArmWorld::AddArm(const Matrix3d& R_base, const Vector3d& p_base, const JointVector& q0) {
  const auto& links = Links();
  // Fixed base (its mass is irrelevant); base frame = DH frame 0 with the CoM at its origin.
  auto mb = std::make_unique<btMultiBody>(kJoints, 4.0, btVector3(0.01, 0.01, 0.01), true, false);
  mb->setBaseWorldTransform(btTransform(ToBtBasis(R_base), ToBt(p_base)));
  Vector3d parent_com = Vector3d::Zero();  // CoM of the parent in the parent's (DH) frame
  for (int i = 0; i < kJoints; ++i) {
    const LinkParams& l = links[static_cast<std::size_t>(i)];
    // Frame i relative to frame i−1 at q = 0: R = Rot_x(α), origin (a, 0, d) [standard DH].
    const Matrix3d R_prev_this = RotX(l.alpha_rad);
    // Joint axis z_{i−1} in frame i; pivot = origin of frame i−1 (on the axis).
    const Vector3d axis = R_prev_this.transpose() * Vector3d::UnitZ();
    const Vector3d pivot_to_com = l.com_m + R_prev_this.transpose() * Vector3d(l.a_m, 0, l.d_m);
    mb->setupRevolute(i, l.mass_kg, ToBt(l.PrincipalInertia()), i - 1,
                      ToBtQuaternion(R_prev_this.transpose()), ToBt(axis), ToBt(-parent_com),
                      ToBt(pivot_to_com), true);
    parent_com = l.com_m;
  }
  mb->finalizeMultiDof();
  mb->setLinearDamping(0.0);
  mb->setAngularDamping(0.0);
  mb->setUseGyroTerm(true);
  mb->setCanSleep(false);
  mb->setHasSelfCollision(false);
  mb->setMaxCoordinateVelocity(1e3);
  for (int i = 0; i < kJoints; ++i) {
    mb->setJointPos(i, q0(i));
    mb->setJointVel(i, 0.0);
  }
  btAlignedObjectArray<btQuaternion> world_to_local;
  btAlignedObjectArray<btVector3> local_origin;
  mb->forwardKinematics(world_to_local, local_origin);
  world_->addMultiBody(mb.get());
  arms_.push_back(std::move(mb));
  return static_cast<int>(arms_.size()) - 1;
}

btRigidBody* ArmWorld::AddBody(double mass_kg, const Vector3d& principal_inertia, const Matrix3d& R,
                               const Vector3d& p) {
  auto shape = std::make_unique<btSphereShape>(0.01);
  auto motion = std::make_unique<btDefaultMotionState>(btTransform(ToBtBasis(R), ToBt(p)));
  btRigidBody::btRigidBodyConstructionInfo ci(mass_kg, motion.get(), shape.get(),
                                              ToBt(principal_inertia));
  ci.m_linearDamping = 0.0;
  ci.m_angularDamping = 0.0;
  ci.m_additionalDamping = false;
  auto body = std::make_unique<btRigidBody>(ci);
  body->setActivationState(DISABLE_DEACTIVATION);
  body->setSleepingThresholds(0.0, 0.0);
  world_->addRigidBody(body.get(), 0, 0);  // group 0, mask 0: never collides
  btRigidBody* out = body.get();
  shapes_.push_back(std::move(shape));
  motion_states_.push_back(std::move(motion));
  bodies_.push_back(std::move(body));
  return out;
}

int ArmWorld::Weld(int arm, btRigidBody* body, const Vector3d& r_body) {
  btMultiBody& mb = *arms_[static_cast<std::size_t>(arm)];
  const int last = kJoints - 1;
  const Vector3d flange_in_link = -Links()[kJoints - 1].com_m;
  const Matrix3d R_link = ToEigen(mb.localFrameToWorld(last, btMatrix3x3::getIdentity()));
  const Matrix3d R_body = ToEigen(body->getWorldTransform().getBasis());
  // Bullet builds the angular rows from frameInA (link) and frameInBᵀ·R_body; with
  // frameInB = I the body's axes are the reference and frameInA = R_linkᵀ R_body keeps the
  // current relative orientation.
  WeldInfo w;
  w.constraint = std::make_unique<btMultiBodyFixedConstraint>(
      &mb, last, body, ToBt(flange_in_link), ToBt(r_body), ToBtBasis(R_link.transpose() * R_body),
      btMatrix3x3::getIdentity());
  w.constraint->setMaxAppliedImpulse(1e30);
  w.arm = arm;
  w.body = body;
  w.r_body = r_body;
  world_->addMultiBodyConstraint(w.constraint.get());
  welds_.push_back(std::move(w));
  return static_cast<int>(welds_.size()) - 1;
}

JointVector ArmWorld::q(int arm) const {
  JointVector out;
  for (int i = 0; i < kJoints; ++i) out(i) = arms_[static_cast<std::size_t>(arm)]->getJointPos(i);
  return out;
}

JointVector ArmWorld::qd(int arm) const {
  JointVector out;
  for (int i = 0; i < kJoints; ++i) out(i) = arms_[static_cast<std::size_t>(arm)]->getJointVel(i);
  return out;
}

void ArmWorld::SetTorques(int arm, const JointVector& tau) {
  btMultiBody& mb = *arms_[static_cast<std::size_t>(arm)];
  for (int i = 0; i < kJoints; ++i) mb.addJointTorque(i, tau(i));
}

void ArmWorld::LinkFrame(int arm, int i, Matrix3d* R, Vector3d* p) const {
  const btMultiBody& mb = *arms_[static_cast<std::size_t>(arm)];
  *R = ToEigen(mb.localFrameToWorld(i - 1, btMatrix3x3::getIdentity()));
  *p = ToEigen(
      mb.localPosToWorld(i - 1, ToBt(Vector3d(-Links()[static_cast<std::size_t>(i - 1)].com_m))));
}

Matrix6d ArmWorld::InverseMassMatrix(int arm) {
  btMultiBody& mb = *arms_[static_cast<std::size_t>(arm)];
  // Fills the articulated-body caches at the current state (the velocities it computes are
  // discarded by restoring them).
  const JointVector qd0 = qd(arm);
  mb.clearForcesAndTorques();
  mb.computeAccelerationsArticulatedBodyAlgorithmMultiDof(dt_, scratch_r_, scratch_v_, scratch_m_,
                                                          false, false, false);
  Matrix6d out;
  btScalar force[6 + kJoints];
  btScalar acc[6 + kJoints];
  for (int j = 0; j < kJoints; ++j) {
    for (double& f : force) f = 0.0;
    force[6 + j] = 1.0;
    mb.calcAccelerationDeltasMultiDof(force, acc, scratch_r_, scratch_v_);
    for (int i = 0; i < kJoints; ++i) out(i, j) = acc[6 + i];
  }
  for (int i = 0; i < kJoints; ++i) mb.setJointVel(i, qd0(i));
  return out;
}

Vector6d ArmWorld::WeldWrenchOnBody(int w) const {
  const WeldInfo& info = welds_[static_cast<std::size_t>(w)];
  btMultiBodyFixedConstraint& c = *info.constraint;
  Vector6d h;
  for (int j = 0; j < 3; ++j) h(j) = -c.getAppliedImpulse(j) / dt_;
  Vector3d t = Vector3d::Zero();
  for (int j = 0; j < 3; ++j) t -= c.getAppliedImpulse(3 + j) / dt_ * info.frame_a_world.col(j);
  h.tail<3>() = t;
  return h;
}

double ArmWorld::WeldPositionError(int w) const {
  const WeldInfo& info = welds_[static_cast<std::size_t>(w)];
  const btMultiBody& mb = *arms_[static_cast<std::size_t>(info.arm)];
  const Vector3d a = ToEigen(mb.localPosToWorld(kJoints - 1, info.constraint->getPivotInA()));
  const Vector3d b = ToEigen(info.body->getCenterOfMassTransform() * ToBt(info.r_body));
  return (a - b).norm();
}

void ArmWorld::Step() {
  for (WeldInfo& w : welds_) {
    const btMultiBody& mb = *arms_[static_cast<std::size_t>(w.arm)];
    w.frame_a_world = ToEigen(mb.localFrameToWorld(kJoints - 1, w.constraint->getFrameInA()));
  }
  world_->stepSimulation(dt_, 0, dt_);
}

}  // namespace wb::ur5
