/// \file
/// Methods on the grasp scene: `opt` recovers the commanded grip from the contact readings
/// (symmetric layout); the others' reports are printed for comparison.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "tests/scenes/method_util.hpp"
#include "tests/scenes/scene_test_util.hpp"

namespace wb::testing {
namespace {

// The contact readings differ from the commanded finger forces (finger inertia residuals, the
// contact solver); GraspScene.HoldsLiftsAndTurns bounds the normal-force deviation at 0.3 N of a
// 5 N grip (measured 0.15 N). The truth is the commanded grip (7.5 N), so opt must match it to
// that deviation: 0.3 N absolute (measured 0.055 N).
constexpr double kGripTolerance = 0.3;

TEST(GraspMethods, OptRecoversGrip) {
  WB_SKIP_UNLESS_METHOD("opt");
  auto scene = MakeScene("grasp", {{"scenario", "symmetric"}});
  const auto v = RecordAll(*scene);
  std::unique_ptr<Method> m = CreateMethod(BuiltinMethods(), "opt", {});
  Decomposition d;
  double worst = 0.0;
  int failed = 0, wrong = 0;
  for (const Sample& s : v) {
    const Status st = m->Decompose(s.problem, &d);
    if (st != Status::kOk) {
      ++failed;
      ADD_FAILURE() << "opt " << StatusName(st) << " at t = " << s.time_s << " (" << d.message
                    << ")";
      continue;
    }
    const double err = std::abs(ComputeDisagreement(s.problem.r, d.h_I).F_I - s.F_I_truth);
    worst = std::max(worst, err);
    if (err > kGripTolerance && ++wrong <= 3) {
      std::cout.precision(17);
      ADD_FAILURE() << "opt F_I " << ComputeDisagreement(s.problem.r, d.h_I).F_I << " vs truth "
                    << s.F_I_truth << " at t = " << s.time_s << "; r =\n"
                    << s.problem.r << "\nh^T =\n"
                    << s.problem.h.transpose();
    }
  }
  std::printf("symmetric grasp: opt |F_I - truth| <= %.3g N, failed on %d, wrong on %d of %zu\n",
              worst, failed, wrong, v.size());
  for (const char* id : {"pm", "pinv", "nonsqueezing", "virtual_linkage"}) {
    const auto r = RunMethod(id, v);
    double mx = 0.0;
    for (std::size_t k = 0; k < r.size(); ++k) {
      mx = std::max(mx, std::abs(r[k].F_I - v[k].F_I_truth));
    }
    std::printf("  %s max |F_I - truth| %.3g N\n", id, mx);
  }
}

}  // namespace
}  // namespace wb::testing
