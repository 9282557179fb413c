/// \file
/// The decomposition methods on the four-UR5 plate scene: every one of the experiment's
/// methods decomposes every sample, and how far the inertia-based methods, given the reduced
/// inertias a Problem carries, are from the eq. 11 reference (which uses the full M_i(q)).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "tests/scenes/method_util.hpp"
#include "tests/scenes/scene_test_util.hpp"

namespace wb::testing {
namespace {

TEST(Ur5PlateMethods, EveryMethodDecomposesEverySample) {
  auto scene = MakeScene("ur5_plate", {{"scenario", "g2"},
                                       {"duration_s", "0.5"},
                                       {"sample_period_s", "0.05"},
                                       {"solver_iterations", "30"}});
  const auto v = RecordAll(*scene);
  ASSERT_EQ(v.size(), 10u);
  double ref_max = 0.0;
  for (const Sample& s : v) ref_max = std::max(ref_max, s.F_I_reference);
  for (const char* id : {"pm", "pinv", "nonsqueezing", "virtual_linkage", "opt", "erhart_hirche",
                         "inertia_weighted"}) {
    ASSERT_TRUE(MethodAvailable(id)) << id;
    const auto r = RunMethod(id, v);  // a non-ok status fails the test
    ASSERT_EQ(r.size(), v.size()) << id;
    double worst = 0.0;
    for (std::size_t k = 0; k < v.size(); ++k) {
      ASSERT_TRUE(std::isfinite(r[k].F_I)) << id;
      worst = std::max(worst, std::abs(r[k].F_I - v[k].F_I_reference));
    }
    std::printf("%-17s max |F_I - eq. 11 reference| %.3g N (reference max %.3g N)\n", id, worst,
                ref_max);
  }
}

}  // namespace
}  // namespace wb::testing
