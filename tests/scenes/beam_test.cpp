/// \file
/// The beam scene alone [Donner2018 Sec. V-B]: catalogue, determinism, truth by construction.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tests/scenes/scene_test_util.hpp"

namespace wb::testing {
namespace {

constexpr double kT = 10.0;  // default duration [s]

std::vector<Sample> Record(const std::vector<std::pair<std::string, std::string>>& v) {
  auto scene = MakeScene("beam", v);
  return RecordAll(*scene);
}

TEST(BeamScene, CatalogueAndDeterminism) {
  ASSERT_NE(FindScene(BuiltinScenes(), "beam"), nullptr);
  auto a = MakeScene("beam", {{"duration_s", "1"}});
  auto b = MakeScene("beam", {{"duration_s", "1"}});
  const auto sa = RecordAll(*a), sb = RecordAll(*b);
  ASSERT_EQ(sa.size(), 100u);
  for (std::size_t k = 0; k < sa.size(); ++k) ASSERT_EQ(sa[k].problem.h, sb[k].problem.h);
  EXPECT_THROW(MakeScene("beam", {{"alpha_peak", "1.5"}}), InputError);
}

TEST(BeamScene, TruthZeroWithoutDisagreement) {
  const auto paper = Record({});
  for (const Sample& s : paper) {
    // Eq. 8 on the readings: the axial effector-inertia residuals (centripetal terms of the
    // effector bodies during rotation) may oppose at noise level; the paper's truth is zero.
    const double scale = std::max(1.0, WrenchMagnitude(s.problem));
    // Measured: up to ~2e-6 of the scale (step-discretised centripetal terms, O(ω³ dt)).
    EXPECT_LE(s.F_I_truth, 1e-4 * scale) << s.time_s;
    EXPECT_EQ(s.T_I_truth, 0.0) << s.time_s;
  }
}

TEST(BeamScene, InjectedDisagreementTruth) {
  const auto disagreeing = Record({{"squeeze_N", "3"}, {"opposing_torque_Nm", "2"}});
  for (const Sample& s : disagreeing) {
    // Squeeze of 3 N always exceeds the axial load share here, so F_I ≈ 3 N minus the load.
    EXPECT_GT(s.F_I_truth, 0.0) << s.time_s;
    // The truth is defined on every sample of this run (the y-forces share a sign while the
    // torques oppose). Once the heading controller has settled (rest phase) T_I is the
    // injected 2 N m; while the residual torque demand decays, T_I = min(|t_1z|, |t_2z|) by
    // eq. 8 on the pure torques differs slightly.
    ASSERT_FALSE(std::isnan(s.F_I_truth)) << s.time_s;
    if (s.time_s >= 0.9 * kT) {
      EXPECT_NEAR(s.T_I_truth, 2.0, 0.05) << s.time_s;
    }
  }
}

}  // namespace
}  // namespace wb::testing
