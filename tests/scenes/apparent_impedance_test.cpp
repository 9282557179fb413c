/// \file
/// Validates how the scenes model effectors: two impedance-controlled effectors rigidly
/// holding a beam in Bullet show the apparent object impedance of Erhart2016 Thm. 2
/// (eq. 31–34), identified by least squares from the simulated motion under a known external
/// wrench.
///
/// Setup [Erhart2016 Sec. V]: effectors of m_i = 10 kg, J_i = 0.5 I kg m² with impedance
/// d_i = 180 N s/m, k_i = 300 N/m, δ_i = 10 N m s/rad, κ_i = 50 N m/rad about their rest pose,
/// at r_i = (0, ∓0.40, 0) m, rigidly attached (btJointFeedback constraints) to a beam of
/// 1.75 kg along y. Chosen here (the paper gives only J_o,x ≈ 0.055 kg m²): J_o = diag(0.055,
/// 0.001, 0.055) kg m² (a slender beam, J_oz = J_ox). No gravity (it only shifts the
/// equilibrium of a linear system). Thm. 2: M = m_o + Σ m_i = 21.75 kg, D = Σ d_i = 360 N s/m,
/// K = Σ k_i = 600 N/m per axis; about x and z, J = J_o + Σ (J_i + m_i ‖r_i‖²) = 4.255 kg m²,
/// D = Σ (δ_i + d_i ‖r_i‖²) = 77.6 N m s, K = Σ (κ_i + k_i ‖r_i‖²) = 196 N m; about y (the
/// beam axis, no lever) J = 1.001 kg m², D = 20 N m s, K = 100 N m.
///
/// Identification: the external wrench is a sum of three sinusoids per axis (distinct
/// frequencies 0.4–3.1 Hz, 6 N / 0.6 N m, so rotations stay below 0.01 rad and the small-angle
/// model holds to < 1e-4). Bullet integrates semi-implicitly, v_{k+1} = v_k + dt a_k with the
/// forces evaluated at (x_k, v_k), so per axis w_k = M (v_{k+1} − v_k)/dt + D v_k + K x_k holds
/// exactly for the rigid model; (M, D, K) is its least-squares solution over 4 s at 1 ms.
/// Tolerance: the 2 %; the residual is the joints' drift correction (ERP) and the
/// O(θ²) rotation nonlinearity, both orders of magnitude smaller (measured values in the
/// failure messages).

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <vector>

#include "scenes/bullet/bullet_world.hpp"

namespace wb::testing {
namespace {

struct Fit {
  double M, D, K;
};

Fit LeastSquares(const std::vector<std::array<double, 4>>& rows) {
  Eigen::MatrixXd A(rows.size(), 3);
  Eigen::VectorXd b(rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    A(i, 0) = rows[k][0];
    A(i, 1) = rows[k][1];
    A(i, 2) = rows[k][2];
    b(i) = rows[k][3];
  }
  const Eigen::Vector3d x = A.colPivHouseholderQr().solve(b);
  return {x(0), x(1), x(2)};
}

TEST(ApparentImpedance, ErhartTheorem2) {
  const double dt = 0.001, T = 4.0;
  const double m_o = 1.75, m_i = 10, J_i = 0.5, d_i = 180, k_i = 300, delta_i = 10, kappa_i = 50;
  const Vector3d J_o(0.055, 0.001, 0.055);
  bullet::WorldSettings ws;
  ws.dt_s = dt;
  ws.gravity_m_per_s2 = Vector3d::Zero();
  bullet::World world(ws);
  bullet::BodySpec beam_spec;
  beam_spec.mass_kg = m_o;
  beam_spec.principal_inertia_kgm2 = J_o;
  btRigidBody* beam = world.AddBody(beam_spec);
  const Vector3d r[2] = {Vector3d(0, -0.4, 0), Vector3d(0, 0.4, 0)};
  btRigidBody* eff[2];
  for (int i = 0; i < 2; ++i) {
    bullet::BodySpec s;
    s.mass_kg = m_i;
    s.principal_inertia_kgm2 = Vector3d::Constant(J_i);
    s.position_m = r[i];
    eff[i] = world.AddBody(s);
    bullet::AttachEffector(&world, beam, eff[i], r[i], bullet::CouplingMask{});
  }

  // Excitation: three sinusoids per axis, frequencies distinct across all six axes [Hz].
  const double freq[6][3] = {{0.4, 1.1, 2.3},  {0.5, 1.3, 2.7},  {0.6, 1.7, 3.1},
                             {0.45, 1.2, 2.5}, {0.55, 1.5, 2.9}, {0.65, 1.9, 3.0}};
  auto excitation = [&](int axis, double t) {
    double v = 0.0;
    for (int k = 0; k < 3; ++k) v += std::sin(6.283185307179586 * freq[axis][k] * t + k);
    return (axis < 3 ? 6.0 : 0.6) * v / 3.0;
  };

  const auto steps = static_cast<int>(std::lround(T / dt));
  std::vector<std::array<double, 4>> rows[6];
  for (auto& r6 : rows) r6.reserve(static_cast<std::size_t>(steps));
  double max_angle = 0.0;
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    // Impedance of each effector about its rest pose [Erhart2016 eq. 27].
    for (int i = 0; i < 2; ++i) {
      const btTransform& tf = eff[i]->getWorldTransform();
      const Vector3d x = bullet::ToEigen(tf.getOrigin()) - r[i];
      const Eigen::AngleAxisd aa(bullet::ToEigen(tf.getBasis()));
      const Vector3d theta = aa.angle() * aa.axis();
      const Vector3d v = bullet::ToEigen(eff[i]->getLinearVelocity());
      const Vector3d w = bullet::ToEigen(eff[i]->getAngularVelocity());
      eff[i]->applyCentralForce(bullet::ToBt(-k_i * x - d_i * v));
      eff[i]->applyTorque(bullet::ToBt(-kappa_i * theta - delta_i * w));
    }
    Vector3d f_ext, t_ext;
    for (int a = 0; a < 3; ++a) {
      f_ext(a) = excitation(a, t);
      t_ext(a) = excitation(a + 3, t);
    }
    beam->applyCentralForce(bullet::ToBt(f_ext));
    beam->applyTorque(bullet::ToBt(t_ext));

    const btTransform& tf = beam->getWorldTransform();
    const Vector3d x0 = bullet::ToEigen(tf.getOrigin());
    const Eigen::AngleAxisd aa(bullet::ToEigen(tf.getBasis()));
    const Vector3d th0 = aa.angle() * aa.axis();
    const Vector3d v0 = bullet::ToEigen(beam->getLinearVelocity());
    const Vector3d w0 = bullet::ToEigen(beam->getAngularVelocity());
    max_angle = std::max(max_angle, aa.angle());
    world.Step();
    const Vector3d v1 = bullet::ToEigen(beam->getLinearVelocity());
    const Vector3d w1 = bullet::ToEigen(beam->getAngularVelocity());
    for (int a = 0; a < 3; ++a) {
      rows[a].push_back({(v1(a) - v0(a)) / dt, v0(a), x0(a), f_ext(a)});
      rows[a + 3].push_back({(w1(a) - w0(a)) / dt, w0(a), th0(a), t_ext(a)});
    }
  }
  EXPECT_LT(max_angle, 0.01);  // small-angle regime of Thm. 2's linearisation

  // [Erhart2016 eq. 31–34] with the values above.
  const double rr = 0.16;  // ‖r_i‖² [m²]
  const Fit expected[6] = {
      {m_o + 2 * m_i, 2 * d_i, 2 * k_i},
      {m_o + 2 * m_i, 2 * d_i, 2 * k_i},
      {m_o + 2 * m_i, 2 * d_i, 2 * k_i},
      {J_o.x() + 2 * (J_i + m_i * rr), 2 * (delta_i + d_i * rr), 2 * (kappa_i + k_i * rr)},
      {J_o.y() + 2 * J_i, 2 * delta_i, 2 * kappa_i},
      {J_o.z() + 2 * (J_i + m_i * rr), 2 * (delta_i + d_i * rr), 2 * (kappa_i + k_i * rr)}};
  // The paper's printed numbers for the translational axes and z.
  EXPECT_DOUBLE_EQ(expected[0].M, 21.75);
  EXPECT_DOUBLE_EQ(expected[0].D, 360.0);
  EXPECT_DOUBLE_EQ(expected[0].K, 600.0);
  EXPECT_NEAR(expected[5].M, 4.255, 1e-12);
  EXPECT_NEAR(expected[5].D, 77.6, 1e-12);
  EXPECT_NEAR(expected[5].K, 196.0, 1e-12);
  const char* names[6] = {"x", "y", "z", "rot x", "rot y", "rot z"};
  for (int a = 0; a < 6; ++a) {
    const Fit f = LeastSquares(rows[a]);
    EXPECT_NEAR(f.M, expected[a].M, 0.02 * expected[a].M) << names[a];
    EXPECT_NEAR(f.D, expected[a].D, 0.02 * expected[a].D) << names[a];
    EXPECT_NEAR(f.K, expected[a].K, 0.02 * expected[a].K) << names[a];
    std::printf("%-5s M %.5g (%.5g)  D %.5g (%.5g)  K %.5g (%.5g)\n", names[a], f.M, expected[a].M,
                f.D, expected[a].D, f.K, expected[a].K);
  }
}

}  // namespace
}  // namespace wb::testing
