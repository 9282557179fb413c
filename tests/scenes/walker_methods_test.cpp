/// \file
/// Decomposition methods on the walker [Donner2018 Sec. V-A, Fig. 10–11]: `opt` matches the
/// truth on every sample; `pm` gives zero in turning and the truth in obstacle; `pinv`,
/// `nonsqueezing` and `virtual_linkage` report disagreement where there is none (turning) and
/// inflate it (obstacle).

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "tests/scenes/method_util.hpp"
#include "tests/scenes/scene_test_util.hpp"

namespace wb::testing {
namespace {

// The sensor readings carry no torque at the handle and no force at the drive exactly
// (turning) or lie on one axis exactly (obstacle), so the truth is exact up to the
// round-off of the readings (1e-13 relative); 1e-6 is the brief's bound for such scenes and
// leaves room for the iterative solver's tolerance.
constexpr double kOptTolerance = 1e-6;

const std::vector<Sample>& Turning() {
  static const std::vector<Sample> s = [] {
    auto scene = MakeScene("walker", {{"scenario", "turning"}});
    return RecordAll(*scene);
  }();
  return s;
}

const std::vector<Sample>& Obstacle() {
  static const std::vector<Sample> s = [] {
    auto scene = MakeScene("walker", {{"scenario", "obstacle"}});
    return RecordAll(*scene);
  }();
  return s;
}

double MeanOf(const std::vector<Disagreement>& d, bool force) {
  double sum = 0.0;
  for (const auto& x : d) sum += force ? x.F_I : x.T_I;
  return sum / static_cast<double>(d.size());
}

TEST(WalkerMethods, OptMatchesTruthTurning) {
  WB_SKIP_UNLESS_METHOD("opt");
  EXPECT_LE(MaxRelativeTruthError(Turning(), RunMethod("opt", Turning())), kOptTolerance);
}

TEST(WalkerMethods, OptMatchesTruthObstacle) {
  WB_SKIP_UNLESS_METHOD("opt");
  EXPECT_LE(MaxRelativeTruthError(Obstacle(), RunMethod("opt", Obstacle())), kOptTolerance);
}

// pm is exact in obstacle (Donner2018 Sec. V-A-3: the walker's interaction point is the
// CoM; closed form, so round-off only). In turning it also reports F_I = 0 (only the human
// applies force) but counts the torque r_1 × f_1 of the handle's small lateral inertial
// reading (|f_1y| < 1e-3 N) as internal where it opposes the drive torque: its error is bounded
// by |r_1 × f_1| per sample, a thousandth of the drive torque.
TEST(WalkerMethods, PointMassMatchesTruth) {
  EXPECT_LE(MaxRelativeTruthError(Obstacle(), RunMethod("pm", Obstacle())), 1e-9);
  const auto d = RunMethod("pm", Turning());
  for (std::size_t k = 0; k < d.size(); ++k) {
    const Problem& p = Turning()[k].problem;
    const double lever_torque = p.r.col(0).cross(p.h.col(0).head<3>()).norm();
    EXPECT_LE(d[k].F_I, 1e-12);
    EXPECT_LE(d[k].T_I, lever_torque + 1e-9 * WrenchMagnitude(p)) << "t = " << Turning()[k].time_s;
  }
}

// Turning: truth 0, yet G† and G+Δ spread the drive's torque and the human's force over both
// effectors with fixed equal shares [Donner2018 Fig. 10(d)-(e)]. The drive torque peaks at
// ~59 N m; any share mismatch of it is tens of N m, so a mean T_I above 1 N m is far outside
// round-off and solver tolerance while far below what these methods report.
TEST(WalkerMethods, TurningPseudoinversesReportFalseDisagreement) {
  for (const char* id : {"pinv", "nonsqueezing"}) {
    const auto d = RunMethod(id, Turning());
    EXPECT_GT(MeanOf(d, false) + MeanOf(d, true), 1.0) << id;
  }
}

TEST(WalkerMethods, TurningVirtualLinkageReportsFalseDisagreement) {
  WB_SKIP_UNLESS_METHOD("virtual_linkage");
  const auto d = RunMethod("virtual_linkage", Turning());
  // VL counts every applied moment as internal: T_I ≈ ½ |t_2| (up to ~30 N m), and the human's
  // lone push as the link's axial force: F_I = ½ |f_1x| (up to ~6 N).
  EXPECT_GT(MeanOf(d, false) + MeanOf(d, true), 1.0);
}

// Obstacle: G†, G+Δ and VL inflate F_I [Donner2018 Fig. 11(c)]. For two collinear forces G†
// splits f_o equally, so F_I = |f_1 − f_2| / 2 ≥ min(|f_1|, |f_2|) = truth (opposing) and
// F_I = |f_1| / 2 > 0 = truth while only the human pushes. Checked per sample (never below the
// truth beyond round-off) and on average: the mean excess is ~3 N over the default run (the
// approach phase; during the stand-off both are ≈ equal and opposite), so 1 N is far above
// round-off and well below what the methods report.
TEST(WalkerMethods, ObstacleOthersInflateDisagreement) {
  std::vector<std::string> ids = {"pinv", "nonsqueezing"};
  if (MethodAvailable("virtual_linkage")) ids.push_back("virtual_linkage");
  const auto& samples = Obstacle();
  for (const std::string& id : ids) {
    const auto d = RunMethod(id, samples);
    double excess = 0.0;
    for (std::size_t k = 0; k < d.size(); ++k) {
      EXPECT_GE(d[k].F_I, samples[k].F_I_truth - 1e-9 * WrenchMagnitude(samples[k].problem))
          << id << " t = " << samples[k].time_s;
      excess += d[k].F_I - samples[k].F_I_truth;
    }
    EXPECT_GT(excess / static_cast<double>(d.size()), 1.0) << id;
  }
}

// erhart_hirche is given each agent's own commanded acceleration (walker_scene.hpp,
// "Commanded accelerations"), so it sees the stand-off: on the x axis through both effectors
// its internal force is |m_2 f_1x − m_1 f_2x| / (m_1 + m_2) on the measured forces (the inertia
// feedforward terms cancel, both points sharing the walker's x acceleration). Fed the walker's
// rigid acceleration instead, as before, it reported F_I ≡ 0 here against a truth of 10 N.
TEST(WalkerMethods, ErhartHircheSeesTheObstacleStandOff) {
  const auto& samples = Obstacle();
  const auto d = RunMethod("erhart_hirche", samples);
  const double m1 = samples.front().problem.mass(0), m2 = samples.front().problem.mass(1);
  double truth_sum = 0.0, eh_sum = 0.0;
  for (std::size_t k = 0; k < d.size(); ++k) {
    const Problem& p = samples[k].problem;
    // The identity is exact up to round-off of the readings (1e-9 relative, as above).
    const double round_off = 1e-9 * std::max(1.0, WrenchMagnitude(p));
    const double expected = std::abs(m2 * p.h(0, 0) - m1 * p.h(0, 1)) / (m1 + m2);
    EXPECT_NEAR(d[k].F_I, expected, round_off) << "t = " << samples[k].time_s;
    // A weighted mean of |f_1x|, |f_2x| where they oppose, so never below the truth.
    EXPECT_GE(d[k].F_I, samples[k].F_I_truth - round_off) << "t = " << samples[k].time_s;
    truth_sum += samples[k].F_I_truth;
    eh_sum += d[k].F_I;
  }
  EXPECT_GT(truth_sum, 0.0);
  EXPECT_GE(eh_sum, truth_sum);
}

}  // namespace
}  // namespace wb::testing
