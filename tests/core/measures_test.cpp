#include "framework/core/measures.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/canonical_problems.hpp"

namespace wb {
namespace {

using testing::DonnerFig2;
using testing::MakeProblem;

Decomposition WithInternal(const Problem& p, const Wrenches& h_I) {
  Decomposition d;
  d.Resize(p.n());
  d.h_I = h_I;
  d.h_M = p.h - h_I;
  return d;
}

TEST(MeasuresTest, DisagreementOfFig2Case3) {
  // Donner2018 Fig. 2(3): f = (3, −1) N, f_I = ±1 N ⇒ F_I = ½(1 + 1) = 1 N [eq. 28].
  const Problem p = DonnerFig2(3, -1);
  Wrenches h_I = Wrenches::Zero(6, 2);
  h_I(0, 0) = 1;
  h_I(0, 1) = -1;
  const Disagreement d = ComputeDisagreement(p.r, h_I);
  EXPECT_DOUBLE_EQ(d.F_I, 1.0);
  EXPECT_DOUBLE_EQ(d.T_I, 0.0);  // forces along the beam axis induce no torque
}

TEST(MeasuresTest, TorqueDisagreementUsesResultantTorque) {
  // t_o,I,i = r_i × f_I,i + t_I,i [Donner2018 eq. 4, 28]: opposing forces perpendicular to the
  // lever at x = ∓1 produce torques of the same sign.
  const Problem p = MakeProblem({Vector3d(-1, 0, 0), Vector3d(1, 0, 0)},
                                {Vector3d(0, 1, 0), Vector3d(0, -1, 0)}, {});
  const Disagreement d = ComputeDisagreement(p.r, p.h);
  EXPECT_DOUBLE_EQ(d.F_I, 1.0);
  EXPECT_DOUBLE_EQ(d.T_I, 1.0);  // ½(|−1| + |−1|)
}

TEST(MeasuresTest, CostMatchesEquation17) {
  const Problem p = MakeProblem({Vector3d(0, 1, 0)}, {Vector3d(3, 0, 4)}, {Vector3d(0, 0, 2)});
  // ‖f‖ = 5, ‖t‖ = 2, ‖r × f‖ = ‖(4, 0, −3)‖ = 5.
  EXPECT_DOUBLE_EQ(Cost(p.r, p.h, {0, 0.5}), 0.5 * 5 + 0.5 * 2);
  EXPECT_DOUBLE_EQ(Cost(p.r, p.h, {1, 0.25}), 0.75 * 5 + 0.25 * 5 + 0.25 * 2);
}

TEST(MeasuresTest, RelativeCostIsNaNWhenNothingIsApplied) {
  EXPECT_TRUE(std::isnan(RelativeCost(0.0, 0.0, MeasureSettings{})));
  EXPECT_DOUBLE_EQ(RelativeCost(1.0, 4.0, MeasureSettings{}), 0.75);  // [Donner2018 eq. 29]
}

TEST(MeasuresTest, LoadSharesOfFig2) {
  // Case (1): effector 1 takes the whole load, α_f,1 = 1 [Donner2018 Fig. 2, eq. 25].
  Eigen::VectorXd a_f(2), a_t(2);
  const Problem p1 = DonnerFig2(2, 0);
  LoadShares(p1.r, p1.h, MeasureSettings{}, a_f, a_t);
  EXPECT_DOUBLE_EQ(a_f(0), 1.0);
  EXPECT_DOUBLE_EQ(a_f(1), 0.0);
  // Case (3): the opposing effector has no share; θ scales the other's projection to 1.
  const Problem p3 = DonnerFig2(3, -1);
  LoadShares(p3.r, p3.h, MeasureSettings{}, a_f, a_t);
  EXPECT_DOUBLE_EQ(a_f(0), 1.0);
  EXPECT_DOUBLE_EQ(a_f(1), 0.0);
  // Case (2): equal shares.
  const Problem p2 = DonnerFig2(1, 1);
  LoadShares(p2.r, p2.h, MeasureSettings{}, a_f, a_t);
  EXPECT_DOUBLE_EQ(a_f(0), 0.5);
  EXPECT_DOUBLE_EQ(a_f(1), 0.5);
  // No resultant torque here: α_t is meaningless, hence NaN [Donner2018 footnote 5].
  EXPECT_TRUE(std::isnan(a_t(0)));
}

TEST(MeasuresTest, LoadSharesSumToOneAndAreNaNWithoutResultant) {
  std::mt19937_64 rng(99);
  for (int k = 0; k < 50; ++k) {
    const Problem p = testing::RandomProblem(rng, 2 + k % 5);
    Eigen::VectorXd a_f(p.n()), a_t(p.n());
    LoadShares(p.r, p.h, MeasureSettings{}, a_f, a_t);
    EXPECT_NEAR(a_f.sum(), 1.0, 1e-12) << "seed 99 case " << k;
    EXPECT_NEAR(a_t.sum(), 1.0, 1e-12);
    EXPECT_GE(a_f.minCoeff(), 0.0);
  }
  const Problem squeeze = DonnerFig2(5, -5);  // f_o = 0: α_f meaningless
  Eigen::VectorXd a_f(2), a_t(2);
  LoadShares(squeeze.r, squeeze.h, MeasureSettings{}, a_f, a_t);
  EXPECT_TRUE(std::isnan(a_f(0)) && std::isnan(a_f(1)));
}

TEST(MeasuresTest, ThetaOfEquation23) {
  // θ(x) = 1 − (A − B)/(A + B) [Donner2018 eq. 23] with p = (3, −1): A = 4, B = 2, θ = 2/3;
  // shares θ·max(p_i/Σp, 0) = (2/3·3/2, 0) = (1, 0).
  Eigen::VectorXd p(2), s(2);
  p << 3, -1;
  ProjectionShares(p, MeasureSettings{}, s);
  EXPECT_DOUBLE_EQ(s(0), 1.0);
  EXPECT_DOUBLE_EQ(s(1), 0.0);
  p << 1, 3;  // no opposition: θ = 1, shares proportional
  ProjectionShares(p, MeasureSettings{}, s);
  EXPECT_DOUBLE_EQ(s(0), 0.25);
  EXPECT_DOUBLE_EQ(s(1), 0.75);
}

TEST(MeasuresTest, EnergySharesAndInternalFlow) {
  // Fig. 2(3) moving at ṗ_o = 1 m/s along x: Ė = (3, −1) W, Ė_I = ½(4 − 2) = 1 W,
  // β = (1, 0) [Donner2018 Sec. IV-B, eq. 26].
  Problem p = DonnerFig2(3, -1);
  p.has_twist = true;
  p.linear_velocity = Vector3d(1, 0, 0);
  Decomposition d = WithInternal(p, Wrenches::Zero(6, 2));
  SampleMeasures m;
  m.Resize(2);
  ComputeMeasures(p, d, MeasureSettings{}, &m);
  EXPECT_DOUBLE_EQ(m.energy_flow_internal, 1.0);
  EXPECT_DOUBLE_EQ(m.beta(0), 1.0);
  EXPECT_DOUBLE_EQ(m.beta(1), 0.0);
  EXPECT_DOUBLE_EQ(m.beta_lin(0), 1.0);
  EXPECT_TRUE(std::isnan(m.beta_rot(0)));  // no rotational energy flow at all
  p.has_twist = false;
  ComputeMeasures(p, d, MeasureSettings{}, &m);
  EXPECT_TRUE(std::isnan(m.beta(0)));
  EXPECT_TRUE(std::isnan(m.energy_flow_internal));
}

// An output whose vectors have the wrong size (a fresh SampleMeasures, or one sized for another
// n) is sized by ComputeMeasures rather than written out of bounds, and gives the same measures
// as a pre-sized one.
TEST(MeasuresTest, ComputeMeasuresSizesItsOutput) {
  Problem p = DonnerFig2(3, -1);
  p.has_twist = true;
  p.linear_velocity = Vector3d(1, 0, 0);
  const Decomposition d = WithInternal(p, Wrenches::Zero(6, 2));
  SampleMeasures sized;
  sized.Resize(2);
  ComputeMeasures(p, d, MeasureSettings{}, &sized);
  for (const Eigen::Index n0 : {Eigen::Index{0}, Eigen::Index{5}}) {
    SampleMeasures m;
    m.Resize(n0);
    ComputeMeasures(p, d, MeasureSettings{}, &m);
    ASSERT_EQ(m.alpha_f.size(), 2);
    ASSERT_EQ(m.beta_rot.size(), 2);
    EXPECT_DOUBLE_EQ(m.alpha_f(1), sized.alpha_f(1));
    EXPECT_DOUBLE_EQ(m.beta(0), sized.beta(0));
    EXPECT_DOUBLE_EQ(m.energy_flow_internal, sized.energy_flow_internal);
  }
}

// A method's own disagreement replaces eq. 28 of h_I in F_I, T_I; eq. 28 of h_I stays
// available as the null-space reading. Fig. 2(1c): the G† split has F_I = 1 N by eq. 28.
TEST(MeasuresTest, OwnDisagreementIsTheMethodsFiAndTi) {
  const Problem p = DonnerFig2(2, 0);
  Wrenches h_I = Wrenches::Zero(6, 2);
  h_I(0, 0) = 1;
  h_I(0, 1) = -1;
  Decomposition d = WithInternal(p, h_I);
  SampleMeasures m;
  m.Resize(2);
  ComputeMeasures(p, d, MeasureSettings{}, &m);
  EXPECT_DOUBLE_EQ(m.F_I, 1.0);
  EXPECT_DOUBLE_EQ(m.F_I_nullspace, 1.0);
  d.has_own_disagreement = true;
  d.own_F_I = 0.25;
  d.own_T_I = 0.5;
  ComputeMeasures(p, d, MeasureSettings{}, &m);
  EXPECT_DOUBLE_EQ(m.F_I, 0.25);
  EXPECT_DOUBLE_EQ(m.T_I, 0.5);
  EXPECT_DOUBLE_EQ(m.F_I_nullspace, 1.0);
  EXPECT_DOUBLE_EQ(m.T_I_nullspace, ComputeDisagreement(p.r, h_I).T_I);
  EXPECT_DOUBLE_EQ(MethodDisagreement(p.r, d).F_I, 0.25);
}

TEST(MeasuresTest, PlausibilityViolation) {
  const Problem p = DonnerFig2(2, 0);
  Wrenches h_M = Wrenches::Zero(6, 2);
  h_M(0, 0) = 2;  // the plausible decomposition of Fig. 2(1b)
  EXPECT_DOUBLE_EQ(PlausibilityViolation(p.r, p.h, h_M), 0.0);
  h_M(0, 0) = 1;  // the pseudoinverse split of Fig. 2(1c): f_M,2 = 1 N although f_2 = 0
  h_M(0, 1) = 1;
  // The ball of f_2 = 0 is the point 0: f_M,2 = (1, 0, 0) lies 1 N outside it. The torque balls
  // hold: levers and forces are all along x, so r_i × f_i = r_i × f_M,i = 0.
  EXPECT_DOUBLE_EQ(PlausibilityViolation(p.r, p.h, h_M), 1.0);
}

}  // namespace
}  // namespace wb
