/// \file
/// The random and snapshots scenes alone: catalogue, determinism, the constructions behind
/// their truth (aligned forces, h in Ker(G)), and the snapshot values.

#include <gtest/gtest.h>

#include <cmath>

#include "framework/core/grasp.hpp"
#include "tests/scenes/scene_test_util.hpp"

namespace wb::testing {
namespace {

constexpr std::uint64_t kSeed = 7;  // printed in every failure via the test name

TEST(RandomScene, CatalogueDeterminismAndRange) {
  const SceneEntry* e = FindScene(BuiltinScenes(), "random");
  ASSERT_NE(e, nullptr);
  EXPECT_TRUE(e->info.time_series);
  auto a = MakeScene("random", {{"effectors_min", "2"}, {"effectors_max", "9"}});
  const auto sa = RecordAll(*a, kSeed), sb = RecordAll(*a, kSeed), sc = RecordAll(*a, kSeed + 1);
  ASSERT_EQ(sa.size(), 101u);  // 1 s at 0.01 s, both ends
  // Eigen's == and != require equal sizes (an assertion in Debug, out-of-bounds reads without
  // it), so n is compared first.
  for (std::size_t k = 0; k < sa.size(); ++k) {
    ASSERT_EQ(sa[k].problem.n(), sb[k].problem.n());
    ASSERT_EQ(sa[k].problem.h, sb[k].problem.h);
    ASSERT_EQ(sa[k].problem.r, sb[k].problem.r);
    EXPECT_TRUE(std::isnan(sa[k].F_I_truth));
  }
  // Another seed draws another problem: another n, or the same n with other wrenches.
  EXPECT_TRUE(sa[0].problem.n() != sc[0].problem.n() || sa[0].problem.h != sc[0].problem.h);
  // n drawn within the range over seeds 1..40, both ends reached.
  int lo = 1000, hi = 0;
  auto short_run =
      MakeScene("random", {{"effectors_min", "2"}, {"effectors_max", "4"}, {"duration_s", "0"}});
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const auto s = RecordAll(*short_run, seed);
    ASSERT_EQ(s.size(), 1u);
    lo = std::min(lo, static_cast<int>(s[0].problem.n()));
    hi = std::max(hi, static_cast<int>(s[0].problem.n()));
    EXPECT_TRUE(s[0].problem.has_inertias());
    EXPECT_TRUE(s[0].problem.has_commanded_acceleration());
    EXPECT_TRUE(s[0].problem.has_twist);
  }
  EXPECT_EQ(lo, 2);
  EXPECT_EQ(hi, 4);
  EXPECT_THROW(MakeScene("random", {{"effectors_min", "5"}, {"effectors_max", "3"}}), InputError);
  EXPECT_THROW(MakeScene("random", {{"scenario", "nope"}}), InputError);
}

TEST(RandomScene, SmoothSeries) {
  // |ḣ| ≤ 2π ν_max F: at dt = 0.01 s, ν_max = 1 Hz, F = 10 N a step changes a force
  // component by at most 0.63 N (the series' Lipschitz bound).
  auto s = MakeScene("random", {});
  const auto v = RecordAll(*s, kSeed);
  for (std::size_t k = 1; k < v.size(); ++k) {
    EXPECT_LE((v[k].problem.h - v[k - 1].problem.h).cwiseAbs().maxCoeff(),
              6.283185307179586 * 1.0 * 10.0 * 0.01 + 1e-12);
  }
}

TEST(RandomScene, AlignedAndInternalConstructions) {
  auto al = MakeScene("random", {{"scenario", "aligned"}, {"effectors_max", "8"}});
  for (const Sample& s : RecordAll(*al, kSeed)) {
    const Problem& p = s.problem;
    const Vector3d d = p.h.col(0).head<3>().normalized();
    for (Eigen::Index i = 0; i < p.n(); ++i) {
      const Vector3d f = p.h.col(i).head<3>();
      EXPECT_NEAR((f - f.dot(d) * d).norm(), 0.0, 1e-12);  // parallel to d …
      EXPECT_GE(f.dot(d), 0.1 * 10.0 - 1e-9);              // … same sense, ≥ 0.1 F
      EXPECT_EQ(p.h.col(i).tail<3>().norm(), 0.0);
    }
    EXPECT_EQ(s.F_I_truth, 0.0);
    EXPECT_EQ(s.T_I_truth, 0.0);
  }
  auto in = MakeScene("random", {{"scenario", "internal"}, {"effectors_max", "8"}});
  for (const Sample& s : RecordAll(*in, kSeed)) {
    // h_o = 0 to round-off (scale: ~10 N per effector, 1 m arms).
    EXPECT_LE(ObjectWrench(s.problem.r, s.problem.h).norm(), 1e-12 * 10.0 * 8);
    EXPECT_EQ(s.h_I_truth, s.problem.h);
    EXPECT_GT(s.F_I_truth, 0.0);
  }
}

TEST(RandomScene, HundredEffectors) {
  auto s = MakeScene("random", {{"effectors_min", "100"},
                                {"effectors_max", "100"},
                                {"scenario", "internal"},
                                {"duration_s", "0.1"}});
  const auto v = RecordAll(*s, kSeed);
  ASSERT_EQ(v.size(), 11u);
  EXPECT_EQ(v[0].problem.n(), 100);
  EXPECT_LE(ObjectWrench(v[0].problem.r, v[0].problem.h).norm(), 1e-10);
}

TEST(SnapshotsScene, ValuesAndTruth) {
  const SceneEntry* e = FindScene(BuiltinScenes(), "snapshots");
  ASSERT_NE(e, nullptr);
  EXPECT_FALSE(e->info.time_series);
  auto s = MakeScene("snapshots", {});
  const auto v = RecordAll(*s);
  ASSERT_EQ(v.size(), 9u);
  // [Donner2018 Fig. 2] truths 0, 0, 1 N; walker turning 0; Erhart2015 eq. 24, 25: 0; pure
  // squeeze 2 N; eq. 24 + 1 N squeeze: 1 N; opposing torques: T_I > 0, F_I = 0.
  const double F[] = {0, 0, 1, 0, 0, 0, 2, 1, 0};
  for (std::size_t k = 0; k < v.size(); ++k) {
    EXPECT_EQ(v[k].time_s, static_cast<double>(k));
    EXPECT_NEAR(v[k].F_I_truth, F[k], 1e-15) << k;
    EXPECT_TRUE(v[k].problem.has_inertias());
    // h_I_truth is internal: G h_I = 0 exactly for these values.
    EXPECT_LE(ObjectWrench(v[k].problem.r, v[k].h_I_truth).norm(), 1e-15) << k;
  }
  for (std::size_t k = 0; k < 8; ++k) EXPECT_EQ(v[k].T_I_truth, 0.0) << k;
  EXPECT_GT(v[8].T_I_truth, 0.0);
  // Erhart2015 eq. 24, 25 load distributions produce t_oz = 1 N m.
  EXPECT_NEAR(ObjectWrench(v[4].problem.r, v[4].problem.h)(5), 1.0, 1e-15);
  EXPECT_NEAR(ObjectWrench(v[5].problem.r, v[5].problem.h)(5), 1.0, 1e-15);
  auto fig2 = MakeScene("snapshots", {{"scenario", "donner_fig2"}});
  EXPECT_EQ(RecordAll(*fig2).size(), 3u);
}

}  // namespace
}  // namespace wb::testing
