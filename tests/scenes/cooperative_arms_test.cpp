/// \file
/// The cooperative-arms scene [Verginis Sec. IV]: only G*_1 = M Gᵀ(G M Gᵀ)⁻¹ keeps the eq. 11
/// internal force near zero (Verginis Thm. 2, Fig. 4); all three track the trajectory.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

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
  // The sensed wrenches carry the plate: their resultant balances its weight and inertia,
  // so it is within a few newtons of m_o g = 4.9 N (tracking accelerations are < 1 m/s²).
  for (const Sample& s : sa) {
    double fz = 0.0;
    for (int i = 0; i < 4; ++i) fz += s.problem.h.col(i).head<3>().norm();
    EXPECT_GT(fz, 1.0);
    EXPECT_LT(fz, 50.0);
  }
  EXPECT_THROW(MakeScene("cooperative_arms", {{"effector_mass_kg", "[1, 2]"}}), InputError);
}

}  // namespace
}  // namespace wb::testing
