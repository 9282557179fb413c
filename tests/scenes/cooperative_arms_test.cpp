/// \file
/// The cooperative-arms scene [Verginis Sec. IV]: only G*_1 = M Gᵀ(G M Gᵀ)⁻¹ keeps the eq. 11
/// internal force near zero (Verginis Thm. 2, Fig. 4); all three track the trajectory.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "framework/catalog.hpp"
#include "tests/scenes/scene_test_util.hpp"

namespace wb::testing {
namespace {

struct ArmsRun {
  double max_internal = 0.0;  // max over samples of ‖h_int‖ (eq. 11) [N, N m]
  std::size_t samples = 0;
};

ArmsRun Record(const char* scenario) {
  auto scene = MakeScene("cooperative_arms", {{"scenario", scenario}, {"duration_s", "2"}});
  ArmsRun run;
  const auto v = RecordAll(*scene);
  run.samples = v.size();
  for (const Sample& s : v) run.max_internal = std::max(run.max_internal, s.h_I_reference.norm());
  return run;
}

TEST(CooperativeArmsScene, OnlyInertiaWeightedDistributionIsInternalForceFree) {
  ASSERT_NE(FindScene(BuiltinScenes(), "cooperative_arms"), nullptr);
  const ArmsRun g1 = Record("g1"), g2 = Record("g2"), g3 = Record("g3");
  ASSERT_EQ(g1.samples, 200u);
  std::printf("max |h_int| (eq. 11) over 2 s: G*_1 %.3g, G*_2 %.3g, G*_3 %.3g\n", g1.max_internal,
              g2.max_internal, g3.max_internal);
  // G*_1: zero by Thm. 2 up to round-off of the 24 × 24 algebra on ~5 N loads (1e-9 is
  // generous for double precision, far below any physical value).
  EXPECT_LE(g1.max_internal, 1e-9);
  // G*_2, G*_3 distribute the plate's weight (4.9 N) and inertia without regard to the agents'
  // masses 3–4.5 kg: internal forces of the order of the load; 0.1 N is far above round-off.
  EXPECT_GT(g2.max_internal, 0.1);
  EXPECT_GT(g3.max_internal, 0.1);
}

// Verginis eq. 11 equals the formulas of inertia_weighted and erhart_hirche (scene header), so
// it is stored as a reference, never as a truth that would rank those methods first.
TEST(CooperativeArmsScene, HasAReferenceAndNoTruth) {
  auto scene = MakeScene("cooperative_arms", {{"scenario", "g2"}, {"duration_s", "0.2"}});
  const auto v = RecordAll(*scene);
  ASSERT_FALSE(v.empty());
  for (const Sample& s : v) {
    EXPECT_TRUE(std::isnan(s.F_I_truth));
    EXPECT_TRUE(std::isnan(s.T_I_truth));
    EXPECT_EQ(s.h_I_truth.size(), 0);
    EXPECT_TRUE(std::isfinite(s.F_I_reference));
    EXPECT_EQ(s.h_I_reference.cols(), 4);
  }
  const SceneInfo& info = FindScene(BuiltinScenes(), "cooperative_arms")->info;
  EXPECT_FALSE(info.reference.empty());
  ASSERT_NE(FindRowRelation(info, "g2", "inertia_weighted"), nullptr);
  EXPECT_EQ(FindRowRelation(info, "g2", "inertia_weighted")->kind, RowKind::kReferenceFormula);
  EXPECT_EQ(FindRowRelation(info, "g2", "pinv"), nullptr);
}

TEST(CooperativeArmsScene, RigidGraspAndDeterminism) {
  auto a = MakeScene("cooperative_arms", {{"duration_s", "0.5"}});
  const auto sa = RecordAll(*a), sb = RecordAll(*a);
  ASSERT_EQ(sa.size(), sb.size());
  for (std::size_t k = 0; k < sa.size(); ++k) ASSERT_EQ(sa[k].problem.h, sb[k].problem.h);
  // The sensed wrenches carry the plate: only they and gravity act on it, so by Newton
  // ‖Σ f_i‖ = m_o ‖a_o − g‖ (a norm, so the sensors' frame {o} and the world frame of the
  // velocities agree). a_o is the mean acceleration over the sample period, (v_k − v_{k−1})/Δt,
  // while the readings are instantaneous: they differ by at most the change of the mean between
  // neighbouring periods, m_o max(‖a_k − a_{k−1}‖, ‖a_{k+1} − a_k‖). The constraint solver's
  // drift correction adds up to 5e-3 N (see CooperativeArmsMethods.InertiaWeightedReproducesEq11).
  constexpr double kPlateMass = 0.5;  // plate_mass_kg default
  const Vector3d g(0.0, 0.0, -9.81);
  std::vector<Vector3d> acc(sa.size(), Vector3d::Zero());
  for (std::size_t k = 1; k < sa.size(); ++k) {
    const double dt = sa[k].time_s - sa[k - 1].time_s;
    acc[k] = (sa[k].problem.linear_velocity - sa[k - 1].problem.linear_velocity) / dt;
  }
  double worst = 0.0;
  for (std::size_t k = 2; k + 1 < sa.size(); ++k) {
    Vector3d resultant = Vector3d::Zero();
    for (int i = 0; i < 4; ++i) resultant += sa[k].problem.h.col(i).head<3>();
    const double expected = kPlateMass * (acc[k] - g).norm();
    const double tol =
        kPlateMass * std::max((acc[k] - acc[k - 1]).norm(), (acc[k + 1] - acc[k]).norm()) + 5e-3;
    worst = std::max(worst, std::abs(resultant.norm() - expected));
    EXPECT_NEAR(resultant.norm(), expected, tol) << "t = " << sa[k].time_s;
  }
  std::printf("max | ||sum f_i|| - m_o ||a_o - g|| | = %.3g N\n", worst);
  EXPECT_THROW(MakeScene("cooperative_arms", {{"effector_mass_kg", "[1, 2]"}}), InputError);
}

}  // namespace
}  // namespace wb::testing
