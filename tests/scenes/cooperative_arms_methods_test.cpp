/// \file
/// What the decomposition methods report on the cooperative-arms scene [Verginis Sec. IV],
/// where the reference is Verginis eq. 11 rather than a Donner2018 Def. 1 truth, and equals
/// two contenders' formulas (inertia_weighted, erhart_hirche), so it is no truth at all.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "tests/scenes/method_util.hpp"
#include "tests/scenes/scene_test_util.hpp"

namespace wb::testing {
namespace {

// Verginis eq. 11 is the inertia-weighted split: the agents' reaction is M (v̇ − α), the
// Gauss-principle projection in the M⁻¹ metric, the same metric as `inertia_weighted`
// (M Gᵀ (G M Gᵀ)⁻¹ on the sample's m_i, J_i). So `inertia_weighted` on the sensed wrenches
// reproduces eq. 11's F_I, up to the sensors' deviation from the commanded wrench (the
// constraint solver's drift correction; measured ≤ 1e-3 N, asserted at 5e-3 N, 1 % of the
// 0.35 N reference). `pinv` reads zero where the agents themselves used G† (g2), the
// self-consistency every pseudoinverse shows for its own distribution.
TEST(CooperativeArmsMethods, InertiaWeightedReproducesEq11) {
  for (const char* scenario : {"g1", "g2", "g3"}) {
    auto scene = MakeScene("cooperative_arms", {{"scenario", scenario}, {"duration_s", "1"}});
    const auto v = RecordAll(*scene);
    const auto iw = RunMethod("inertia_weighted", v);
    const auto pinv = RunMethod("pinv", v);
    double worst = 0.0, ref = 0.0, pinv_max = 0.0;
    for (std::size_t k = 0; k < v.size(); ++k) {
      worst = std::max(worst, std::abs(iw[k].F_I - v[k].F_I_reference));
      ref = std::max(ref, v[k].F_I_reference);
      pinv_max = std::max(pinv_max, pinv[k].F_I);
    }
    std::printf("%s: eq. 11 max F_I %.4g N, |inertia_weighted - eq. 11| <= %.3g N, pinv max %.3g\n",
                scenario, ref, worst, pinv_max);
    EXPECT_LE(worst, 5e-3) << scenario;
    if (std::string(scenario) == "g2") {
      EXPECT_LE(pinv_max, 5e-3);
    }
    if (std::string(scenario) == "g1") {
      EXPECT_GT(pinv_max, 0.1);  // pinv reports G*_1's split as internal
    }
  }
}

// erhart_hirche, given each agent's free acceleration α_i = M_i⁻¹(u_i − g_i), computes eq. 11
// itself [Erhart2016 eq. 53 is the same Gauss-principle constraint wrench], up to what the
// sample carries: its twist is read after the step, while eq. 11 used the one before (the
// centripetal terms differ by O(|ω| |ω̇| |r| dt)), and nothing else. The bound asked for is
// 1e-3 N, under 0.3 % of the 0.35 N g2/g3 references, far below any ranking difference
// (measured: 2.3e-6 N on g2/g3, 3.7e-4 N on g1 during the first samples). Fed the plate's
// rigid accelerations, as before, it reported F_I = 0 against references of 0.35 N.
TEST(CooperativeArmsMethods, ErhartHircheReproducesEq11) {
  for (const char* scenario : {"g1", "g2", "g3"}) {
    auto scene = MakeScene("cooperative_arms", {{"scenario", scenario}, {"duration_s", "1"}});
    const auto v = RecordAll(*scene);
    const auto eh = RunMethod("erhart_hirche", v);
    double worst = 0.0, ref = 0.0;
    for (std::size_t k = 0; k < v.size(); ++k) {
      worst = std::max(worst, std::abs(eh[k].F_I - v[k].F_I_reference));
      ref = std::max(ref, v[k].F_I_reference);
    }
    std::printf("%s: eq. 11 max F_I %.4g N, |erhart_hirche - eq. 11| <= %.3g N\n", scenario, ref,
                worst);
    EXPECT_LE(worst, 1e-3) << scenario;
    if (std::string(scenario) != "g1") {
      EXPECT_GT(ref, 0.1) << scenario;
    }
  }
}

// What opt reports (Donner2018 Def. 1) on the G*_1 run. Def. 1 and eq. 11 part ways, so there
// is no truth to compare with; what holds for any answer of opt, checked with the measures'
// own functions, not the solver's certificates:
// - every sample solves (a failure is reported with the instance);
// - h_M is plausible: its distance outside the balls (19)–(21) is at most 1e-6 of the largest
//   applied force or torque (opt accepts relative residuals of 1e-10 with the ipm, 1e-11 with
//   Ipopt; 1e-6 is far above either and far below any physical violation);
// - F_I ≤ ½ Σ ‖f_i‖: f_I,i = f_i − f_M,i lies in the same ball of diameter [0, f_i] as f_M,i
//   (the ball is symmetric about f_i/2), so ‖f_I,i‖ ≤ ‖f_i‖ — up to the same 1e-6;
// - J(h_M) ≤ J(h), to 1e-6 relative (opt's gap tolerance is 1e-13 of J, Ipopt's 1e-11): h_M = h is
//   feasible, so the optimum cannot cost more.
TEST(CooperativeArmsMethods, OptReport) {
  WB_SKIP_UNLESS_METHOD("opt");
  auto scene = MakeScene("cooperative_arms", {{"scenario", "g1"}, {"duration_s", "0.2"}});
  const auto v = RecordAll(*scene);
  std::unique_ptr<Method> m = CreateMethod(BuiltinMethods(), "opt", {});
  Decomposition d;
  double mx = 0.0;
  int failed = 0;
  for (const Sample& s : v) {
    const Problem& p = s.problem;
    const Status st = m->Decompose(p, &d);
    if (st != Status::kOk) {
      ++failed;
      ADD_FAILURE() << "opt " << StatusName(st) << " at t = " << s.time_s << " (" << d.message
                    << "); r =\n"
                    << p.r << "\nh =\n"
                    << p.h.transpose();
      continue;
    }
    const double scale = std::max(1.0, p.h.cwiseAbs().maxCoeff());
    const double F_I = ComputeDisagreement(p.r, d.h_I).F_I;
    mx = std::max(mx, F_I);
    EXPECT_LE(PlausibilityViolation(p.r, p.h, d.h_M), 1e-6 * scale) << "t = " << s.time_s;
    EXPECT_LE(F_I, 0.5 * p.h.topRows<3>().colwise().norm().sum() + 1e-6 * scale)
        << "t = " << s.time_s;
    const CostWeights weights;  // opt's defaults
    EXPECT_LE(Cost(p.r, d.h_M, weights), Cost(p.r, p.h, weights) * (1.0 + 1e-6))
        << "t = " << s.time_s;
  }
  EXPECT_EQ(failed, 0);
  std::printf("opt on G*_1: max F_I %.3g N over %zu samples\n", mx, v.size());
}

}  // namespace
}  // namespace wb::testing
