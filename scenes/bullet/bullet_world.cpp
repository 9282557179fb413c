/// \file
/// Bullet world owner and sensor helpers (see bullet_world.hpp).

#include "scenes/bullet/bullet_world.hpp"

#include <stdexcept>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#include <BulletDynamics/ConstraintSolver/btGeneric6DofSpring2Constraint.h>
#include <LinearMath/btTransformUtil.h>
#pragma GCC diagnostic pop

namespace wb::bullet {

World::World(const WorldSettings& settings) : settings_(settings) {
  if (!(settings_.dt_s > 0.0)) throw std::invalid_argument("bullet::World: dt_s must be > 0");
  collision_configuration_ = std::make_unique<btDefaultCollisionConfiguration>();
  dispatcher_ = std::make_unique<btCollisionDispatcher>(collision_configuration_.get());
  broadphase_ = std::make_unique<btDbvtBroadphase>();
  solver_ = std::make_unique<btSequentialImpulseConstraintSolver>();
  world_ = std::make_unique<btDiscreteDynamicsWorld>(dispatcher_.get(), broadphase_.get(),
                                                     solver_.get(), collision_configuration_.get());
  world_->setGravity(ToBt(settings_.gravity_m_per_s2));
  btContactSolverInfo& info = world_->getSolverInfo();
  info.m_numIterations = settings_.solver_iterations;
  info.m_erp = settings_.joint_erp;
  info.m_erp2 = settings_.joint_erp;
  // Deterministic order; no early exit on a loose residual threshold.
  info.m_solverMode &= ~SOLVER_RANDMIZE_ORDER;
  info.m_leastSquaresResidualThreshold = 0.0;
}

World::~World() {
  // Constraints first, then bodies, then the world (reverse of creation).
  for (auto& c : constraints_) world_->removeConstraint(c.get());
  for (auto& b : bodies_) world_->removeRigidBody(b.get());
  constraints_.clear();
  bodies_.clear();
}

btRigidBody* World::AddBody(const BodySpec& spec) {
  std::unique_ptr<btCollisionShape> shape;
  const bool collides = spec.box_half_extents_m.minCoeff() > 0.0 || spec.sphere_radius_m > 0.0 ||
                        spec.cylinder_radius_m > 0.0;
  if (spec.sphere_radius_m > 0.0) {
    shape = std::make_unique<btSphereShape>(spec.sphere_radius_m);
  } else if (spec.cylinder_radius_m > 0.0) {
    shape = std::make_unique<btCylinderShapeZ>(
        btVector3(spec.cylinder_radius_m, spec.cylinder_radius_m, spec.cylinder_half_height_m));
  } else if (collides) {
    shape = std::make_unique<btBoxShape>(ToBt(spec.box_half_extents_m));
  } else {
    shape = std::make_unique<btSphereShape>(0.01);
  }
  btTransform pose(ToBtBasis(spec.rotation), ToBt(spec.position_m));
  auto motion = std::make_unique<btDefaultMotionState>(pose);
  btRigidBody::btRigidBodyConstructionInfo ci(spec.mass_kg, motion.get(), shape.get(),
                                              ToBt(spec.principal_inertia_kgm2));
  ci.m_friction = spec.friction;
  ci.m_rollingFriction = 0.0;
  ci.m_spinningFriction = 0.0;
  ci.m_restitution = 0.0;
  ci.m_linearDamping = 0.0;
  ci.m_angularDamping = 0.0;
  ci.m_additionalDamping = false;
  auto body = std::make_unique<btRigidBody>(ci);
  body->setActivationState(DISABLE_DEACTIVATION);
  body->setSleepingThresholds(0.0, 0.0);
  if (!spec.rotates) body->setAngularFactor(btVector3(0, 0, 0));
  if (spec.planar) {
    body->setLinearFactor(btVector3(1, 1, 0));
    body->setAngularFactor(btVector3(0, 0, 1));
  }
  if (collides) {
    world_->addRigidBody(body.get());
  } else {
    // Group 0 and mask 0: no broadphase pairs, never collides.
    world_->addRigidBody(body.get(), 0, 0);
  }
  btRigidBody* raw = body.get();
  shapes_.push_back(std::move(shape));
  motion_states_.push_back(std::move(motion));
  bodies_.push_back(std::move(body));
  return raw;
}

btTypedConstraint* World::AddConstraint(std::unique_ptr<btTypedConstraint> constraint,
                                        bool feedback, bool disable_collisions_between_linked) {
  btTypedConstraint* raw = constraint.get();
  if (feedback) {
    auto fb = std::make_unique<btJointFeedback>();
    raw->setJointFeedback(fb.get());
    raw->enableFeedback(true);
    feedbacks_.push_back(std::move(fb));
  }
  world_->addConstraint(raw, disable_collisions_between_linked);
  constraints_.push_back(std::move(constraint));
  return raw;
}

void World::Step() {
  // maxSubSteps = 0: exactly one step of dt (no interpolation, no accumulator).
  world_->stepSimulation(settings_.dt_s, 0, settings_.dt_s);
}

btTypedConstraint* AttachEffector(World* world, btRigidBody* object, btRigidBody* effector,
                                  const Vector3d& r_o, const CouplingMask& mask) {
  btTransform frame_in_object(btMatrix3x3::getIdentity(), ToBt(r_o));
  // Effector frame: its CoM, axes aligned with {o} at the attached pose.
  const btMatrix3x3 rel =
      effector->getWorldTransform().getBasis().transpose() * object->getWorldTransform().getBasis();
  btTransform frame_in_effector(rel, btVector3(0, 0, 0));
  auto c = std::make_unique<btGeneric6DofSpring2Constraint>(*object, *effector, frame_in_object,
                                                            frame_in_effector);
  btVector3 lin_lo, lin_hi, ang_lo, ang_hi;
  for (int k = 0; k < 3; ++k) {
    // lower > upper frees a degree of freedom; lower == upper locks it.
    lin_lo[k] = mask.linear[k] ? 0.0 : 1.0;
    lin_hi[k] = 0.0;
    ang_lo[k] = mask.angular[k] ? 0.0 : 1.0;
    ang_hi[k] = 0.0;
  }
  c->setLinearLowerLimit(lin_lo);
  c->setLinearUpperLimit(lin_hi);
  c->setAngularLowerLimit(ang_lo);
  c->setAngularUpperLimit(ang_hi);
  return world->AddConstraint(std::move(c), /*feedback=*/true);
}

Vector6d SensedWrench(const btTypedConstraint& constraint, const Matrix3d& R_solve,
                      const Vector3d& r_o, bool object_is_a) {
  const btJointFeedback* fb = constraint.getJointFeedback();
  if (fb == nullptr) throw std::logic_error("SensedWrench: constraint has no feedback");
  const btVector3& f_w = object_is_a ? fb->m_appliedForceBodyA : fb->m_appliedForceBodyB;
  const btVector3& t_w = object_is_a ? fb->m_appliedTorqueBodyA : fb->m_appliedTorqueBodyB;
  const Matrix3d& R = R_solve;
  Vector6d h;
  h.head<3>() = R.transpose() * ToEigen(f_w);
  // Feedback torque is about the object's CoM; the sensor reports the pure torque at r_i.
  h.tail<3>() = R.transpose() * ToEigen(t_w) - r_o.cross(h.head<3>());
  return h;
}

BodyState ReadState(const btRigidBody& body) {
  BodyState s;
  const btTransform& T = body.getWorldTransform();
  s.position_m = ToEigen(T.getOrigin());
  s.rotation = ToEigen(T.getBasis());
  s.linear_velocity = s.rotation.transpose() * ToEigen(body.getLinearVelocity());
  s.angular_velocity = s.rotation.transpose() * ToEigen(body.getAngularVelocity());
  return s;
}

NonholonomicWheel::NonholonomicWheel(btRigidBody& body, const Vector3d& lateral_axis_o)
    : btTypedConstraint(D6_SPRING_2_CONSTRAINT_TYPE, body),
      axis_o_(ToBt(lateral_axis_o.normalized())) {}

void NonholonomicWheel::getInfo1(btConstraintInfo1* info) {
  info->m_numConstraintRows = 1;
  info->nub = 0;
}

void NonholonomicWheel::getInfo2(btConstraintInfo2* info) {
  // The orientation at the end of the step, integrated exactly as Bullet integrates it.
  const btTransform& T = m_rbA.getWorldTransform();
  btTransform predicted;
  btTransformUtil::integrateTransform(T, btVector3(0, 0, 0), omega_, 1.0 / info->fps, predicted);
  const btVector3 axis = predicted.getBasis() * axis_o_;
  info->m_J1linearAxis[0] = axis.x();
  info->m_J1linearAxis[1] = axis.y();
  info->m_J1linearAxis[2] = axis.z();
  // Contact point at the CoM: no angular part.
  info->m_constraintError[0] = 0.0;  // velocity-level: lateral velocity 0, no drift term
  info->cfm[0] = 0.0;
  info->m_lowerLimit[0] = -SIMD_INFINITY;
  info->m_upperLimit[0] = SIMD_INFINITY;
}

void NonholonomicWheel::setParam(int, btScalar, int) {}

btScalar NonholonomicWheel::getParam(int, int) const { return 0.0; }

}  // namespace wb::bullet
