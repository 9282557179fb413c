/// \file
/// The beam scene and the methods on it [Donner2018 Sec. V-B, Fig. 13]: `opt` (and `beam2d`)
/// report the truth throughout; `pm` reports F_I ≠ 0 during rotation; `pinv` is zero only
/// where m* = 1 during rotation and α = 0.5 during translation; `virtual_linkage` has
/// F_I = 0 during pure rotation; injected squeeze and opposing torques are recovered.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tests/scenes/method_util.hpp"
#include "tests/scenes/scene_test_util.hpp"

namespace wb::testing {
namespace {

constexpr double kT = 10.0;  // default duration [s]

const std::vector<Sample>& Paper() {
  static const std::vector<Sample> s = [] {
    auto scene = MakeScene("beam", {});
    return RecordAll(*scene);
  }();
  return s;
}

const std::vector<Sample>& Disagreeing() {
  static const std::vector<Sample> s = [] {
    auto scene = MakeScene("beam", {{"squeeze_N", "3"}, {"opposing_torque_Nm", "2"}});
    return RecordAll(*scene);
  }();
  return s;
}

// The readings differ from the commanded wrench by the effector-inertia residual
// m_i (ẍ^d − ẍ); where the truth argument needs sign-aligned torque contributions, noise of
// that size near zero demand can flip a sign. The residual is measured below
// (BeamScene.ReadingsNearCommand) at < 1e-4 of the wrench scale; 1e-4 is therefore the
// stated tolerance of "matches the truth" for this scene.
constexpr double kBeamTolerance = 1e-4;

TEST(BeamMethods, OptMatchesTruth) {
  WB_SKIP_UNLESS_METHOD("opt");
  EXPECT_LE(MaxRelativeTruthError(Paper(), RunMethod("opt", Paper())), kBeamTolerance);
  EXPECT_LE(MaxRelativeTruthError(Disagreeing(), RunMethod("opt", Disagreeing())), kBeamTolerance);
}

TEST(BeamMethods, Beam2dZeroThroughout) {
  WB_SKIP_UNLESS_METHOD("beam2d");
  EXPECT_LE(MaxRelativeTruthError(Paper(), RunMethod("beam2d", Paper())), kBeamTolerance);
}

// Phases of the default run: rotation [0, 3), combined [3, 6), translation [6, 9), rest.
bool InPureRotation(double t) { return t < 0.3 * kT; }

TEST(BeamMethods, PointMassReportsForceDisagreementDuringRotation) {
  const auto d = RunMethod("pm", Paper());
  double max_rot = 0.0;
  for (std::size_t k = 0; k < d.size(); ++k) {
    if (InPureRotation(Paper()[k].time_s)) max_rot = std::max(max_rot, d[k].F_I);
  }
  // The opposing y-forces that create the torque are ~|t_oz| m*/J_o* ≈ 0.3–0.8 N; pm calls
  // them internal. 0.1 N is far above the truth's tolerance.
  EXPECT_GT(max_rot, 0.1);
}

TEST(BeamMethods, PinvZeroOnlyWhereAgentsUseGDagger) {
  const auto d = RunMethod("pinv", Paper());
  int window = 0, nonzero = 0;
  for (std::size_t k = 0; k < d.size(); ++k) {
    const double t = Paper()[k].time_s;
    const double scale = std::max(1.0, WrenchMagnitude(Paper()[k].problem));
    const double v = d[k].F_I + d[k].T_I;
    if (t < 0.1 * kT || t >= 0.85 * kT) {
      EXPECT_LE(v, kBeamTolerance * scale) << "t = " << t;  // m* = 1 or α = 0.5: h = G† h_o
    } else if (t > 0.2 * kT && t < 0.55 * kT) {
      // m* = 4 with rotation demanded: G† shares differ from G_M^+'s. The reported value
      // scales with the torque demand, which passes through small values mid-turn, so
      // require a clear 1e-3 (10× the tolerance) on 90 % of the window.
      ++window;
      nonzero += v > 1e-3 ? 1 : 0;
    }
  }
  EXPECT_GE(nonzero, 0.9 * window);
}

TEST(BeamMethods, VirtualLinkageForceZeroDuringPureRotation) {
  WB_SKIP_UNLESS_METHOD("virtual_linkage");
  const auto d = RunMethod("virtual_linkage", Paper());
  for (std::size_t k = 0; k < d.size(); ++k) {
    const double t = Paper()[k].time_s;
    if (!InPureRotation(t)) continue;
    EXPECT_LE(d[k].F_I, kBeamTolerance * std::max(1.0, WrenchMagnitude(Paper()[k].problem)))
        << "t = " << t;
  }
}

}  // namespace
}  // namespace wb::testing
