/// \file
/// Methods on the random and snapshots scenes: `opt` recovers every constructed truth
/// (snapshots, random `aligned`, random `internal`), and the closed-form methods reproduce
/// Donner2018 Fig. 2 and the walker-turning findings.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include "tests/scenes/method_util.hpp"
#include "tests/scenes/scene_test_util.hpp"

namespace wb::testing {
namespace {

// The sensor reading equals the constructed wrench here, so the 1e-6 relative applies.
constexpr double kExactTruth = 1e-6;

// Tolerance per snapshot: the 1e-6 of the wrench scale, plus √gap for opt's reported
// relative duality gap. Where an optimum lies on the boundary of a ball (19)–(21) whose cost is
// flat across it (zero multiplier: strict complementarity fails, as in snapshot 7, Erhart2015
// eq. 24 plus a 1 N squeeze, f_M,1 = (0, −0.25, 0)), an interior point approaches it with slack
// and multiplier both ~√μ, and μ ≈ gap · J / (number of cones) with J ≤ the wrench scale: the
// primal error, and with it |F_I − truth|, is ≲ √gap of the scale. Elsewhere √gap is ~1e-7.
TEST(SnapshotsMethods, OptMatchesTruth) {
  WB_SKIP_UNLESS_METHOD("opt");
  auto s = MakeScene("snapshots", {});
  const auto v = RecordAll(*s);
  std::unique_ptr<Method> m = CreateMethod(BuiltinMethods(), "opt", {});
  Decomposition d;
  for (std::size_t k = 0; k < v.size(); ++k) {
    ASSERT_EQ(m->Decompose(v[k].problem, &d), Status::kOk) << "snapshot " << k << ": " << d.message;
    const Disagreement got = MethodDisagreement(v[k].problem.r, d);
    const double scale = std::max(1.0, WrenchMagnitude(v[k].problem));
    const double gap = std::isfinite(d.duality_gap) ? std::max(d.duality_gap, 0.0) : 0.0;
    const double tol = kExactTruth + std::sqrt(gap);
    EXPECT_LE(std::abs(got.F_I - v[k].F_I_truth) / scale, tol)
        << "snapshot " << k << ": opt F_I = " << got.F_I << ", truth " << v[k].F_I_truth << ", gap "
        << d.duality_gap;
    EXPECT_LE(std::abs(got.T_I - v[k].T_I_truth) / scale, tol)
        << "snapshot " << k << ": opt T_I = " << got.T_I << ", truth " << v[k].T_I_truth << ", gap "
        << d.duality_gap;
    std::printf("snapshot %zu: |F_I - truth| %.3g, |T_I - truth| %.3g of the scale, gap %.3g\n", k,
                std::abs(got.F_I - v[k].F_I_truth) / scale,
                std::abs(got.T_I - v[k].T_I_truth) / scale, d.duality_gap);
  }
}

TEST(SnapshotsMethods, ClosedFormFindings) {
  auto s = MakeScene("snapshots", {});
  const auto v = RecordAll(*s);
  const auto pm = RunMethod("pm", v), pinv = RunMethod("pinv", v);
  // Fig. 2: G† splits f_o equally: f_G+,I = (1, −1) in case (1), 0 in (2), (2, −2) in (3).
  EXPECT_NEAR(pinv[0].F_I, 1.0, 1e-12);
  EXPECT_NEAR(pinv[1].F_I, 0.0, 1e-12);
  EXPECT_NEAR(pinv[2].F_I, 2.0, 1e-12);
  // pm on a 1-D case is eq. 8 [Donner2018 Prop. 2]; walker turning: pm zero, pinv not.
  for (int k : {0, 1, 2, 3})
    EXPECT_NEAR(pm[static_cast<std::size_t>(k)].F_I, v[static_cast<std::size_t>(k)].F_I_truth,
                1e-12)
        << k;
  EXPECT_GT(pinv[3].F_I + pinv[3].T_I, 0.1);
}

// opt on every sample; a solver failure is reported once per seed with the instance (17
// digits), then counted.
void ExpectOptOnRandom(const char* scenario) {
  auto s = MakeScene("random", {{"scenario", scenario},
                                {"duration_s", "0.2"},
                                {"effectors_min", "2"},
                                {"effectors_max", "6"}});
  std::unique_ptr<Method> m = CreateMethod(BuiltinMethods(), "opt", {});
  Decomposition d;
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    const auto v = RecordAll(*s, seed);
    int failed = 0;
    double worst = 0.0;
    for (const Sample& x : v) {
      const Status st = m->Decompose(x.problem, &d);
      if (st != Status::kOk) {
        if (failed++ == 0) {
          std::ostringstream os;
          os.precision(17);
          os << "r =\n" << x.problem.r << "\nh^T =\n" << x.problem.h.transpose();
          ADD_FAILURE() << scenario << ", seed " << seed << ", n = " << x.problem.n() << ": opt "
                        << StatusName(st) << " at t = " << x.time_s << " (" << d.message << "); "
                        << os.str();
        }
        continue;
      }
      const Disagreement got = ComputeDisagreement(x.problem.r, d.h_I);
      const double scale = std::max(1.0, WrenchMagnitude(x.problem));
      worst = std::max(
          worst,
          std::max(std::abs(got.F_I - x.F_I_truth), std::abs(got.T_I - x.T_I_truth)) / scale);
    }
    EXPECT_EQ(failed, 0) << scenario << ", seed " << seed << ": opt failed on " << failed << " of "
                         << v.size() << " samples";
    EXPECT_LE(worst, kExactTruth) << scenario << ", seed " << seed << ", n = " << v[0].problem.n();
  }
}

TEST(RandomMethods, OptMatchesAlignedTruth) {
  WB_SKIP_UNLESS_METHOD("opt");
  ExpectOptOnRandom("aligned");
}

TEST(RandomMethods, OptMatchesInternalTruth) {
  WB_SKIP_UNLESS_METHOD("opt");
  ExpectOptOnRandom("internal");
}

TEST(RandomMethods, EveryMethodRunsOnGeneral) {
  // Every built-in method accepts the samples (dynamic inputs present; status ok). gm_plus is
  // left out: it needs m_i* with Σ m_i* r_i = 0 [Erhart2015 eq. 14], which its default m* = 1
  // violates on a random grasp (it answers not_applicable, correctly).
  auto s =
      MakeScene("random", {{"duration_s", "0.05"}, {"effectors_min", "3"}, {"effectors_max", "3"}});
  const auto v = RecordAll(*s, 5);
  for (const char* id : {"pm", "pinv", "nonsqueezing", "inertia_weighted", "virtual_linkage",
                         "erhart_hirche", "opt"}) {
    if (!MethodAvailable(id)) continue;
    const auto d = RunMethod(id, v);
    ASSERT_EQ(d.size(), v.size()) << id;
  }
}

}  // namespace
}  // namespace wb::testing
