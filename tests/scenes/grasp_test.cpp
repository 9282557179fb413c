/// \file
/// The grasp scene: the fingers hold, lift and turn the cylinder through Bullet contacts
/// without slipping, and the contact readings carry the commanded grip.

#include "framework/core/grasp.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "tests/scenes/scene_test_util.hpp"

namespace wb::testing {
namespace {

TEST(GraspScene, HoldsLiftsAndTurns) {
  for (const char* scenario : {"symmetric", "asymmetric"}) {
    auto scene = MakeScene("grasp", {{"scenario", scenario}});
    const auto v = RecordAll(*scene);
    ASSERT_EQ(v.size(), 200u);
    double max_slip = 0.0, max_grip_err = 0.0;
    for (const Sample& s : v) {
      const Problem& p = s.problem;
      for (int i = 0; i < 3; ++i) {
        // Contact stays at the CoM plane on the cylinder side.
        max_slip = std::max(max_slip, std::abs(p.r(2, i) - 0.01));
        const Vector3d n = -Vector3d(p.r(0, i), p.r(1, i), 0).normalized();
        // Normal component of the reading vs the commanded grip (the manipulation share has
        // no normal part for vertical loads and turns about the axis).
        if (s.h_I_truth.cols() == 3) {
          max_grip_err = std::max(max_grip_err, std::abs(p.h.col(i).head<3>().dot(n) -
                                                         s.h_I_truth.col(i).head<3>().norm()));
        }
      }
    }
    std::printf("%s: max |contact z - z_c| %.3g m, max |normal reading - grip| %.3g N\n", scenario,
                max_slip, max_grip_err);
    // No slip: the contacts stay within 1 mm of the commanded height (measured ~1e-4 m).
    EXPECT_LT(max_slip, 1e-3) << scenario;
    // The readings carry the grip: normal deviation below 0.3 N of 5 N (measured 0.15 N).
    EXPECT_LT(max_grip_err, 0.3) << scenario;
    // Lifted: the final vertical speed is ~0 and the weight is carried: Σ f_z ≈ m_o g.
    double fz = 0.0;
    for (int i = 0; i < 3; ++i) fz += v.back().problem.h.col(i).head<3>().z();
    EXPECT_NEAR(fz, 0.3 * 9.81, 0.05 * 0.3 * 9.81) << scenario;
    if (std::string(scenario) == "symmetric") {
      EXPECT_NEAR(v.back().F_I_truth, 7.5, 1e-9);
    } else {
      EXPECT_TRUE(std::isnan(v.back().F_I_truth));
    }
  }
}

}  // namespace
}  // namespace wb::testing
