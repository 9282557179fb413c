/// \file
/// The UR5 arm model (KDL) checked against Bullet's Featherstone multibody built independently
/// from the same parameter table (forward kinematics, mass matrix, gravity and Coriolis through
/// the forward dynamics) and against finite differences (Jacobian, J̇ q̇).

#include "scenes/ur5_plate/ur5_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <cstdio>
#include <random>

#include "scenes/ur5_plate/ur5_bullet.hpp"

namespace wb::testing {
namespace {

using ur5::JointVector;

JointVector RandomJoints(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  JointVector q;
  for (int i = 0; i < ur5::kJoints; ++i) q(i) = u(rng);
  return q;
}

// A base pose that is neither the identity nor axis aligned, so frame mix-ups show.
Matrix3d BaseRotation() {
  return (Eigen::AngleAxisd(0.7, Vector3d::UnitZ()) * Eigen::AngleAxisd(0.2, Vector3d::UnitX()))
      .toRotationMatrix();
}
const Vector3d kBasePosition(0.3, -0.2, 0.1);
const Vector3d kGravity(0, 0, -9.81);

TEST(Ur5Model, ForwardKinematicsMatchesBulletLinkFrames) {
  ur5::Model model(BaseRotation().transpose() * kGravity);
  std::mt19937_64 rng(3);
  double worst_p = 0.0, worst_R = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const JointVector q = RandomJoints(rng, 3.0);
    ur5::ArmWorld world(1e-3, kGravity, 10);
    const int arm = world.AddArm(BaseRotation(), kBasePosition, q);
    for (int i = 1; i <= ur5::kJoints; ++i) {
      Matrix3d R_k, R_b;
      Vector3d p_k, p_b;
      model.Frame(q, i, &R_k, &p_k);
      world.LinkFrame(arm, i, &R_b, &p_b);
      worst_p = std::max(worst_p, (BaseRotation() * p_k + kBasePosition - p_b).norm());
      worst_R = std::max(worst_R, (BaseRotation() * R_k - R_b).norm());
    }
  }
  std::printf("FK KDL vs Bullet over 20 random q, frames 1-6: %.2e m, %.2e (rotation)\n", worst_p,
              worst_R);
  // Two independent chains of double-precision products over < 1 m: round-off is ~1e-15.
  EXPECT_LT(worst_p, 1e-12);
  EXPECT_LT(worst_R, 1e-12);
  // The flange at q = 0 [DH table]: x = a_2 + a_3, y = −(d_4 + d_6), z = d_1 − d_5.
  Matrix3d R0;
  Vector3d p0;
  model.Flange(JointVector::Zero(), &R0, &p0);
  EXPECT_NEAR(p0.x(), -0.81725, 1e-12);
  EXPECT_NEAR(p0.y(), -0.19145, 1e-12);
  EXPECT_NEAR(p0.z(), 0.089159 - 0.09465, 1e-12);
}

TEST(Ur5Model, MassMatrixMatchesBulletArticulatedBody) {
  ur5::Model model(Vector3d::Zero());
  std::mt19937_64 rng(5);
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const JointVector q = RandomJoints(rng, 3.0);
    ur5::ArmWorld world(1e-3, Vector3d::Zero(), 10);
    const int arm = world.AddArm(BaseRotation(), kBasePosition, q);
    ur5::Kinematics k;
    model.Compute(q, JointVector::Zero(), &k);
    const Matrix6d Minv_bullet = world.InverseMassMatrix(arm);
    const Matrix6d Minv_kdl = k.M_q.inverse();
    worst = std::max(worst, (Minv_bullet - Minv_kdl).norm() / Minv_kdl.norm());
    ASSERT_LT((k.M_q - k.M_q.transpose()).norm(), 1e-12 * k.M_q.norm());
  }
  std::printf("M_q^-1 KDL vs Bullet, worst relative difference over 20 q: %.2e\n", worst);
  // Both are exact recursive algorithms (CRBA vs ABA); condition numbers of M_q reach ~1e3.
  EXPECT_LT(worst, 1e-9);
}

// Forward dynamics in Bullet under τ = M_q a + C q̇ + g from KDL gives q̈ = a: one step of
// Bullet's semi-implicit Euler changes q̇ by exactly dt q̈(q, q̇, τ), so (q̇' − q̇)/dt = a tests
// M_q, the Coriolis and the gravity torques of KDL against Bullet's articulated-body algorithm.
TEST(Ur5Model, InverseDynamicsMatchesBulletForwardDynamics) {
  const Matrix3d R_base = BaseRotation();
  ur5::Model model(R_base.transpose() * kGravity);
  std::mt19937_64 rng(7);
  double worst = 0.0, scale = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const JointVector q = RandomJoints(rng, 3.0), qd = RandomJoints(rng, 2.0),
                      a = RandomJoints(rng, 5.0);
    const double dt = 1e-3;
    ur5::ArmWorld world(dt, kGravity, 10);
    const int arm = world.AddArm(R_base, kBasePosition, q);
    for (int i = 0; i < ur5::kJoints; ++i) world.arm(arm).setJointVel(i, qd(i));
    ur5::Kinematics k;
    model.Compute(q, qd, &k);
    const JointVector tau = k.M_q * a + k.coriolis + k.gravity;
    world.SetTorques(arm, tau);
    world.Step();
    const JointVector qdd = (world.qd(arm) - qd) / dt;
    worst = std::max(worst, (qdd - a).norm());
    scale = std::max(scale, a.norm());
  }
  std::printf("q'' under KDL inverse dynamics vs commanded a: worst %.2e rad/s^2 (|a| <= %.1f)\n",
              worst, scale);
  // (q̇' − q̇)/dt loses ~|q̇|·1e-16/1e-3 to cancellation; 1e-8 leaves room for the condition
  // of M_q and is far below any modelling error (a wrong CoM gives ~1e-1).
  EXPECT_LT(worst, 1e-8);
}

TEST(Ur5Model, JacobianAndJdotQdotMatchFiniteDifferences) {
  ur5::Model model(Vector3d::Zero());
  std::mt19937_64 rng(11);
  double worst_J = 0.0, worst_Jd = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const JointVector q = RandomJoints(rng, 3.0), qd = RandomJoints(rng, 2.0);
    ur5::Kinematics k;
    model.Compute(q, qd, &k);
    const double h = 1e-6;
    Matrix6d J_fd;
    for (int j = 0; j < ur5::kJoints; ++j) {
      JointVector qp = q, qm = q;
      qp(j) += h;
      qm(j) -= h;
      Matrix3d Rp, Rm;
      Vector3d pp, pm;
      model.Flange(qp, &Rp, &pp);
      model.Flange(qm, &Rm, &pm);
      J_fd.block<3, 1>(0, j) = (pp - pm) / (2 * h);
      const Matrix3d W = (Rp - Rm) / (2 * h) * k.R.transpose();  // S(ω) per unit q̇_j
      J_fd.block<3, 1>(3, j) = Vector3d(W(2, 1), W(0, 2), W(1, 0));
    }
    worst_J = std::max(worst_J, (J_fd - k.J).norm());
    // J̇ q̇ = d/dt (J(q) q̇) at fixed q̇, along q(t) = q + t q̇.
    ur5::Kinematics kp, km;
    model.Compute(q + h * qd, qd, &kp);
    model.Compute(q - h * qd, qd, &km);
    const Vector6d jdqd_fd = (kp.J - km.J) / (2 * h) * qd;
    worst_Jd = std::max(worst_Jd, (jdqd_fd - k.jdot_qdot).norm());
  }
  std::printf("J vs FD: %.2e, Jdot qdot vs FD: %.2e\n", worst_J, worst_Jd);
  // Central differences with h = 1e-6: truncation O(h²) ~1e-12, round-off ~1e-16/h = 1e-10.
  EXPECT_LT(worst_J, 1e-8);
  EXPECT_LT(worst_Jd, 1e-7);
}

// The task-space inertia is the inertia a flange wrench meets: Bullet's response of the free
// arm (zero velocity, no gravity) to a flange wrench w is v̇ = J M_q⁻¹ Jᵀ w = M_i⁻¹ w.
TEST(Ur5Model, TaskSpaceInertiaIsTheFlangeResponseInBullet) {
  ur5::Model model(Vector3d::Zero());
  std::mt19937_64 rng(13);
  double worst = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    const JointVector q = RandomJoints(rng, 3.0);
    ur5::Kinematics k;
    model.Compute(q, JointVector::Zero(), &k);
    // Away from singularities (the scene keeps σ_min(J) well above this; see the scene test).
    if (Eigen::JacobiSVD<Matrix6d>(k.J).singularValues()(5) < 0.05) continue;
    const Matrix6d Mi = ur5::TaskSpaceInertia(k);
    ur5::ArmWorld world(1e-3, Vector3d::Zero(), 10);
    const int arm = world.AddArm(Matrix3d::Identity(), Vector3d::Zero(), q);
    const Matrix6d Minv_b = world.InverseMassMatrix(arm);
    const Matrix6d response = k.J * Minv_b * k.J.transpose();
    worst = std::max(worst, (response * Mi - Matrix6d::Identity()).norm());
  }
  std::printf("J M_q^-1(Bullet) J^T M_i(KDL) - I: worst %.2e\n", worst);
  // (J M_q⁻¹ Jᵀ) M_i − I amplifies round-off by cond(J)² cond(M_q) (up to ~1e7 at
  // σ_min(J) ≥ 0.05); a wrong frame or inertia gives O(1).
  EXPECT_LT(worst, 1e-8);
}

}  // namespace
}  // namespace wb::testing
