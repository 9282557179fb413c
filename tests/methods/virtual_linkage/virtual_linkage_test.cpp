/// \file
/// `virtual_linkage` against Donner2018 Sec. V-B's statements on the beam and the geometry of
/// Williams & Khatib's linkage.

#include "methods/virtual_linkage/virtual_linkage.hpp"

#include <gtest/gtest.h>

#include <random>

#include "framework/core/grasp.hpp"
#include "framework/core/measures.hpp"
#include "tests/support/canonical_problems.hpp"
#include "tests/support/invariants.hpp"

namespace wb {
namespace {

constexpr std::uint64_t kSeed = 1993;
// Closed-form method on O(1) wrenches: every comparison is round-off of a few 3 × 3 solves and a
// small least squares, far below 1e-10 of the 1–10 N scale used here.
constexpr double kTol = 1e-10;

Decomposition RunVl(const Problem& p) {
  VirtualLinkageMethod method{VirtualLinkageMethod::Params{}};
  Decomposition d;
  method.Decompose(p, &d);
  return d;
}

/// Donner2018 eq. 30–32 for the beam of Sec. V-B (r = ∓1 m along x, J_i* = 1 kg m²):
/// f_i = m*/m_o* f_o + m*/J_o* S(r_i)ᵀ t_o, t_i = J*/J_o* t_o, then eq. 34 with load share α.

Problem BeamWrench(double m_star, const Vector3d& f_o, double t_oz, double alpha) {
  const Vector3d r1(-1, 0, 0), r2(1, 0, 0);
  const double m_o = 2.0 * m_star;
  const double j_o = 2.0 * 1.0 + m_star * (r1.squaredNorm() + r2.squaredNorm());  // eq. 32 (z)
  const Vector3d t_o(0, 0, t_oz);
  Vector3d f1 = m_star / m_o * f_o + m_star / j_o * (-r1.cross(t_o));
  Vector3d f2 = m_star / m_o * f_o + m_star / j_o * (-r2.cross(t_o));
  const Vector3d t_i = 1.0 / j_o * t_o;
  const double shift = -f1.x() + 2.0 * alpha * f1.x();  // eq. 34, Ker(G) = [1 0…0 −1 0…0]
  f1.x() += shift;
  f2.x() -= shift;
  return testing::MakeProblem({r1, r2}, {f1, f2}, {t_i, t_i});
}

// Donner2018 V-B: "according to the virtual linkage model, internal force only occurs along the
// x-direction of the beam. Thus F_I = 0 during pure rotation." The link tension is zero, so the
// method's F_I (eq. 28 of the tensions' forces) is zero. Its h_I = h − h_M also holds the
// transverse forces that compensate the applied z-torques (G h_I = 0), of magnitude
// |Σ t_iz| / l each: eq. 28 of that is the F_I_nullspace reading, |Σ t_iz| / 2 for l = 2.
TEST(VirtualLinkage, BeamPureRotationHasZeroInternalForce) {
  for (double m_star : {1.0, 2.0, 4.0}) {
    for (double tau : {-3.0, 0.7, 2.5}) {
      SCOPED_TRACE("m* " + std::to_string(m_star) + " tau " + std::to_string(tau));
      const Problem p = BeamWrench(m_star, Vector3d::Zero(), tau, 0.5);
      const Decomposition d = RunVl(p);
      ASSERT_EQ(d.status, Status::kOk);
      EXPECT_TRUE(d.message.empty()) << d.message;
      ASSERT_EQ(d.auxiliary.size(), 8);
      EXPECT_NEAR(d.auxiliary(0), 0.0, kTol);  // tension
      ASSERT_TRUE(d.has_own_disagreement);
      EXPECT_NEAR(MethodDisagreement(p.r, d).F_I, 0.0, kTol);
      EXPECT_NEAR(d.h_I(0, 0), 0.0, kTol);
      EXPECT_NEAR(d.h_I(0, 1), 0.0, kTol);
      const double sum_tz = p.h(5, 0) + p.h(5, 1);
      EXPECT_GT(std::abs(sum_tz), 0.1);  // the applied torques are there, so the two differ
      EXPECT_NEAR(ComputeDisagreement(p.r, d.h_I).F_I, std::abs(sum_tz) / 2.0, kTol);
      EXPECT_TRUE(testing::SatisfiesDecompositionInvariants(p, d));
    }
  }
}

// Donner2018 V-B: VL "assumes that rotation around the z-axis should be caused by forces instead
// of torques and interprets any applied torque along z as internal torque": t_M = 0, t_I = t,
// and the method's T_I (eq. 28) is ½ Σ |t_iz| (the tensions act along the beam, through the
// effectors, so they add no moment about the CoM).
TEST(VirtualLinkage, AnyAppliedZTorqueIsInternal) {
  std::mt19937_64 rng(kSeed);
  std::normal_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    SCOPED_TRACE("seed " + std::to_string(kSeed) + " trial " + std::to_string(trial));
    const double l = 0.5 + std::abs(unit(rng));
    const Problem p =
        testing::MakeProblem({Vector3d(-l / 2, 0, 0), Vector3d(l / 2, 0, 0)},
                             {Vector3d(unit(rng), unit(rng), 0), Vector3d(unit(rng), unit(rng), 0)},
                             {Vector3d(0, 0, unit(rng)), Vector3d(0, 0, unit(rng))});
    const Decomposition d = RunVl(p);
    ASSERT_EQ(d.status, Status::kOk);
    EXPECT_NEAR(d.h_M.bottomRows<3>().cwiseAbs().maxCoeff(), 0.0, kTol);
    EXPECT_NEAR((d.h_I.bottomRows<3>() - p.h.bottomRows<3>()).cwiseAbs().maxCoeff(), 0.0, kTol);
    // The bending moments reported for the one link are exactly the applied z-torques.
    EXPECT_NEAR(d.auxiliary(4), p.h(5, 0), kTol);
    EXPECT_NEAR(d.auxiliary(7), p.h(5, 1), kTol);
    const Disagreement own = MethodDisagreement(p.r, d);
    EXPECT_NEAR(own.T_I, 0.5 * (std::abs(p.h(5, 0)) + std::abs(p.h(5, 1))), kTol);
    EXPECT_NEAR(own.F_I, 0.5 * std::abs(p.h(0, 0) - p.h(0, 1)), kTol);  // |axial at the centre|
    EXPECT_TRUE(testing::SatisfiesDecompositionInvariants(p, d));
  }
}

// Donner2018 V-B: VL "computes the axial force in the center of the beam and assigns its absolute
// value to F_I, which results in F_I ≠ 0 for load distributions α ≠ 0.5". For the uniform beam
// the axial force at the centre is N = f_1x − ½ m_o a_x = (f_1x − f_2x)/2, the link tension is
// −N (compression when the agents squeeze), and F_I = |N| in every phase, with or without
// rotation. Example: α = 0.75 of f_o = 4 N: f_1x = 3, f_2x = 1, N = 1 N, τ = −1 N.
TEST(VirtualLinkage, BeamUnequalLoadShareGivesAxialForceAtCentre) {
  {
    const Problem p = BeamWrench(1.0, Vector3d(4, 0, 0), 0.0, 0.75);
    ASSERT_NEAR(p.h(0, 0), 3.0, 1e-12);
    const Decomposition d = RunVl(p);
    EXPECT_NEAR(d.auxiliary(0), -1.0, kTol);
    EXPECT_NEAR(MethodDisagreement(p.r, d).F_I, 1.0, kTol);
  }
  for (double alpha : {0.0, 0.2, 0.5, 0.75, 1.0}) {
    for (double m_star : {1.0, 3.0}) {
      for (double tau : {0.0, 1.5}) {
        SCOPED_TRACE("alpha " + std::to_string(alpha) + " m* " + std::to_string(m_star) + " tau " +
                     std::to_string(tau));
        const Problem p = BeamWrench(m_star, Vector3d(2.0, 0.5, 0), tau, alpha);
        const Decomposition d = RunVl(p);
        ASSERT_EQ(d.status, Status::kOk);
        const double axial_centre = (p.h(0, 0) - p.h(0, 1)) / 2.0;
        EXPECT_NEAR(d.auxiliary(0), -axial_centre, kTol);
        const Disagreement own = MethodDisagreement(p.r, d);
        EXPECT_NEAR(own.F_I, std::abs(axial_centre), kTol);
        EXPECT_NEAR(own.T_I, 0.5 * (std::abs(p.h(5, 0)) + std::abs(p.h(5, 1))), kTol);
        if (alpha != 0.5) {
          EXPECT_GT(own.F_I, 0.1);
        }
        if (tau == 0.0) {  // no applied moments: the two readings agree
          EXPECT_NEAR(ComputeDisagreement(p.r, d.h_I).F_I, own.F_I, kTol);
        }
        EXPECT_TRUE(testing::SatisfiesDecompositionInvariants(p, d));
      }
    }
  }
}

// The method's own measures are reset by every Decompose: n = 1 (nothing internal) after a beam
// with applied moments reports eq. 28 of h_I again.
TEST(VirtualLinkage, OwnDisagreementIsClearedByTheNextDecompose) {
  VirtualLinkageMethod method{VirtualLinkageMethod::Params{}};
  Decomposition d;
  ASSERT_EQ(method.Decompose(BeamWrench(2.0, Vector3d::Zero(), 1.0, 0.5), &d), Status::kOk);
  EXPECT_TRUE(d.has_own_disagreement);
  const Problem single =
      testing::MakeProblem({Vector3d(0.1, 0, 0)}, {Vector3d(1, 2, 0)}, {Vector3d(0, 0, 0.5)});
  ASSERT_EQ(method.Decompose(single, &d), Status::kOk);
  EXPECT_FALSE(d.has_own_disagreement);
  EXPECT_EQ(MethodDisagreement(single.r, d).T_I, 0.0);
}

// One link with moments: axial moment shared, twist ½(t_0 − t_1)·e, bending = perpendicular parts.
TEST(VirtualLinkage, TwoEffectorsTwistAndBending) {
  const Problem p = testing::MakeProblem({Vector3d(-1, 0, 0), Vector3d(1, 0, 0)},
                                         {Vector3d::Zero(), Vector3d::Zero()},
                                         {Vector3d(1, 0.5, 0), Vector3d(-0.2, 0, 0.3)});
  const Decomposition d = RunVl(p);
  ASSERT_EQ(d.status, Status::kOk);
  EXPECT_NEAR(d.h_M(3, 0), 0.4, kTol);  // ½ (1 − 0.2) about the link axis
  EXPECT_NEAR(d.h_M(3, 1), 0.4, kTol);
  EXPECT_NEAR(d.auxiliary(1), 0.6, kTol);  // twist
  EXPECT_NEAR(d.auxiliary(3), 0.5, kTol);  // b_0 = (0, 0.5, 0)
  EXPECT_NEAR(d.auxiliary(7), 0.3, kTol);  // b_1 = (0, 0, 0.3)
  // The perpendicular moments sum to (0, 0.5, 0.3), produced by transverse forces ±(0.15, −0.25)/…
  // Own T_I: the joints hold t_i − t_M,i = (0.6, 0.5, 0) and (−0.6, 0, 0.3), no tension.
  EXPECT_NEAR(d.own_F_I, 0.0, kTol);
  EXPECT_NEAR(d.own_T_I, 0.5 * (std::hypot(0.6, 0.5) + std::hypot(0.6, 0.3)), kTol);
  EXPECT_TRUE(testing::SatisfiesDecompositionInvariants(p, d));
}

// Equilateral triangle squeezed by forces F toward the centroid: each node sees
// Σ_j τ (r_i − r_j)/L = 3τ ρ_i / L = √3 τ ρ̂_i, so τ = −F/√3 in every link, and h_M = 0.
TEST(VirtualLinkage, TriangleSqueezeIsEqualCompression) {
  const double F = 2.0;
  std::vector<Vector3d> r, f;
  for (int i = 0; i < 3; ++i) {
    const double a = 2.0 * M_PI * i / 3.0;
    r.emplace_back(0.1 * std::cos(a), 0.1 * std::sin(a), 0.0);
    f.push_back(-F * r.back().normalized());
  }
  const Problem p = testing::MakeProblem(r, f, {});
  const Decomposition d = RunVl(p);
  ASSERT_EQ(d.status, Status::kOk);
  EXPECT_TRUE(d.message.empty()) << d.message;
  ASSERT_EQ(d.auxiliary.size(), 4);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(d.auxiliary(k), -F / std::sqrt(3.0), kTol);
  EXPECT_NEAR(d.auxiliary(3), 0.0, kTol);
  EXPECT_NEAR(d.h_M.cwiseAbs().maxCoeff(), 0.0, kTol);
  EXPECT_NEAR(d.own_F_I, 1.5 * F, kTol);  // ½ Σ ‖f_i‖: the tensions carry every squeeze force
}

/// Rebuilds f_I from the construction: tensions along links + moment-compensating forces.
void ExpectTensionsReproduceNullSpaceForces(const Problem& p, const Decomposition& d) {
  const Eigen::Index n = p.n();
  // f_null = f − (min-norm forces-only distribution of [Σf; Σ r×f]) = f_I − f_comp, where the
  // moment-compensating forces f_comp are what the forces-only distribution of [0; −Σ t] gives.
  Problem comp = p;
  comp.h.topRows<3>().setZero();
  const Decomposition d_comp = RunVl(comp);  // h_M of [0; t] = forces producing Σ t (and n=2 axial)
  Eigen::Index k = 0;
  Wrenches tension_forces = Wrenches::Zero(6, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i + 1; j < n; ++j, ++k) {
      const Vector3d u = (p.r.col(i) - p.r.col(j)).normalized();
      tension_forces.col(i).head<3>() += d.auxiliary(k) * u;
      tension_forces.col(j).head<3>() -= d.auxiliary(k) * u;
    }
  }
  const Wrenches f_comp = -d_comp.h_M;  // forces compensating the applied moments
  const Eigen::MatrixXd rebuilt = tension_forces.topRows<3>() + f_comp.topRows<3>();
  EXPECT_LT((rebuilt - d.h_I.topRows<3>()).cwiseAbs().maxCoeff(), 1e-9);
  // The method's own F_I, T_I are eq. 28 of Williams & Khatib's internal wrench: the tensions'
  // forces and the applied moments (non-collinear effectors: no moment is manipulation).
  Wrenches own = tension_forces;
  own.bottomRows<3>() = p.h.bottomRows<3>();
  const Disagreement expected = ComputeDisagreement(p.r, own);
  ASSERT_TRUE(d.has_own_disagreement);
  EXPECT_NEAR(d.own_F_I, expected.F_I, 1e-9);
  EXPECT_NEAR(d.own_T_I, expected.T_I, 1e-9);
}

// n = 4 non-coplanar: 6 links = 3n − 6, unique tensions reproduce f_null exactly. n = 5, 6: more
// links than 3n − 6 (minimum-norm tensions), still exact, and τ ∈ range(Eᵀ) (minimum norm).
// n = 8, 12: the tensions come from E Eᵀ instead of E; same checks.
TEST(VirtualLinkage, TensionsReproduceInternalForces) {
  std::mt19937_64 rng(kSeed + 1);
  for (int n : {3, 4, 5, 6, 8, 12}) {
    for (int trial = 0; trial < 5; ++trial) {
      SCOPED_TRACE("seed " + std::to_string(kSeed + 1) + " n " + std::to_string(n));
      const Problem p = testing::RandomProblem(rng, n);
      const Decomposition d = RunVl(p);
      ASSERT_EQ(d.status, Status::kOk);
      EXPECT_TRUE(d.message.empty()) << d.message;
      ASSERT_EQ(d.auxiliary.size(), n * (n - 1) / 2 + 1);
      EXPECT_LT(d.auxiliary(n * (n - 1) / 2), 1e-9);  // nothing left over
      ExpectTensionsReproduceNullSpaceForces(p, d);
      EXPECT_TRUE(testing::SatisfiesDecompositionInvariants(p, d));
    }
  }
}

TEST(VirtualLinkage, DegenerateGeometryIsHandledAndReported) {
  // Three collinear effectors with transverse (bending) squeeze.
  {
    const Problem p =
        testing::MakeProblem({Vector3d(-1, 0, 0), Vector3d(0, 0, 0), Vector3d(1, 0, 0)},
                             {Vector3d(1, 1, 0), Vector3d(0, -2, 0), Vector3d(-1, 1, 0)},
                             {Vector3d(0.3, 0, 0), Vector3d::Zero(), Vector3d::Zero()});
    const Decomposition d = RunVl(p);
    ASSERT_EQ(d.status, Status::kOk);
    EXPECT_NE(d.message.find("collinear"), std::string::npos) << d.message;
    EXPECT_TRUE(d.h_M.allFinite());
    EXPECT_NEAR(d.h_M(3, 0), 0.1, kTol);                      // axial moment 0.3 shared by three
    EXPECT_NEAR(d.auxiliary(3), 2.0 * std::sqrt(1.5), 1e-9);  // ‖(0,1,0,0,−2,0,0,1,0)‖ missed
    EXPECT_TRUE(testing::SatisfiesDecompositionInvariants(p, d));
  }
  // Four coplanar effectors (square) with the out-of-plane internal mode f_z = (1, −1, 1, −1):
  // no resultant, not representable by in-plane links.
  {
    const Problem p = testing::MakeProblem(
        {Vector3d(1, 1, 0), Vector3d(-1, 1, 0), Vector3d(-1, -1, 0), Vector3d(1, -1, 0)},
        {Vector3d(0, 0, 1), Vector3d(0, 0, -1), Vector3d(0, 0, 1), Vector3d(0, 0, -1)}, {});
    const Decomposition d = RunVl(p);
    ASSERT_EQ(d.status, Status::kOk);
    EXPECT_NE(d.message.find("coplanar"), std::string::npos) << d.message;
    EXPECT_NEAR(d.h_M.cwiseAbs().maxCoeff(), 0.0, kTol);
    EXPECT_NEAR(d.auxiliary.head(6).cwiseAbs().maxCoeff(), 0.0, kTol);
    EXPECT_NEAR(d.auxiliary(6), 2.0, kTol);
  }
  // Three effectors coinciding away from the CoM: their centroid differs from r_i by rounding
  // (1 ulp), which must not be taken for lever arms.
  {
    const Vector3d c(0.3, -0.2, 0.1);
    const Problem p =
        testing::MakeProblem({c, c, c}, {Vector3d(1, 2, 0), Vector3d(-3, 0, 1), Vector3d(0, 1, 1)},
                             {Vector3d(0, 0, 1), Vector3d(0.5, 0, 0), Vector3d::Zero()});
    const Decomposition d = RunVl(p);
    ASSERT_EQ(d.status, Status::kOk);
    EXPECT_NE(d.message.find("coincide"), std::string::npos) << d.message;
    const Vector6d h_o = ObjectWrench(p.r, p.h);
    for (Eigen::Index i = 0; i < 3; ++i) {
      EXPECT_LT((d.h_M.col(i).head<3>() - h_o.head<3>() / 3.0).norm(), kTol);
      EXPECT_LT((d.h_M.col(i).tail<3>() - (h_o.tail<3>() - c.cross(h_o.head<3>())) / 3.0).norm(),
                kTol);
    }
    EXPECT_TRUE(testing::SatisfiesDecompositionInvariants(p, d));
  }
  // Coincident effectors.
  {
    const Problem p = testing::MakeProblem({Vector3d(0.2, 0, 0), Vector3d(0.2, 0, 0)},
                                           {Vector3d(1, 0, 0), Vector3d(-3, 0, 0)},
                                           {Vector3d(0, 0, 1), Vector3d(0, 0, 1)});
    const Decomposition d = RunVl(p);
    ASSERT_EQ(d.status, Status::kOk);
    EXPECT_NE(d.message.find("coincide"), std::string::npos) << d.message;
    EXPECT_NEAR(d.h_M(5, 0), 1.0, kTol);
    EXPECT_TRUE(testing::SatisfiesDecompositionInvariants(p, d));
  }
}

TEST(VirtualLinkage, ConformanceRotationAndPermutation) {
  std::mt19937_64 rng(kSeed + 2);
  for (const auto& np : testing::ConformanceProblems(kSeed)) {
    SCOPED_TRACE(np.name);
    const Problem& p = np.problem;
    const Decomposition d = RunVl(p);
    ASSERT_EQ(d.status, Status::kOk);
    EXPECT_TRUE(testing::SatisfiesDecompositionInvariants(p, d));
    const Matrix3d R = testing::RandomRotation(rng);
    const Decomposition dr = RunVl(testing::Rotated(p, R));
    for (Eigen::Index i = 0; i < p.n(); ++i) {
      EXPECT_LT((dr.h_M.col(i).head<3>() - R * d.h_M.col(i).head<3>()).norm(), 1e-9);
      EXPECT_LT((dr.h_M.col(i).tail<3>() - R * d.h_M.col(i).tail<3>()).norm(), 1e-9);
    }
    std::vector<int> perm(static_cast<size_t>(p.n()));
    for (size_t k = 0; k < perm.size(); ++k) perm[k] = static_cast<int>(perm.size() - 1 - k);
    const Decomposition dp = RunVl(testing::Permuted(p, perm));
    for (Eigen::Index i = 0; i < p.n(); ++i) {
      EXPECT_LT((dp.h_M.col(i) - d.h_M.col(perm[static_cast<size_t>(i)])).norm(), 1e-9);
    }
  }
}

}  // namespace
}  // namespace wb
