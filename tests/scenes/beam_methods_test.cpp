/// \file
/// The beam scene and the methods on it [Donner2018 Sec. V-B, Fig. 13]: `opt` (and `beam2d`)
/// report the truth throughout; `pm` reports F_I ≠ 0 during rotation; `pinv` is zero only
/// where m* = 1 during rotation and α = 0.5 during translation; `virtual_linkage`'s F_I is the
/// axial force at the beam centre (0 in pure rotation) and its T_I the applied torques;
/// injected squeeze and opposing torques are recovered where their truth is defined.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <memory>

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

// Runs opt over `samples` and checks it against the truth where the truth is defined,
// reporting solver failures separately from wrong answers, with the instance.
void ExpectOptMatches(const std::vector<Sample>& samples, const char* run) {
  std::unique_ptr<Method> m = CreateMethod(BuiltinMethods(), "opt", {});
  Decomposition d;
  int defined = 0, failed = 0, wrong = 0;
  double worst = 0.0;
  for (const Sample& s : samples) {
    if (std::isnan(s.F_I_truth)) continue;
    ++defined;
    const Status st = m->Decompose(s.problem, &d);
    if (st != Status::kOk) {
      ++failed;
      ADD_FAILURE() << run << ": opt status " << StatusName(st) << " at t = " << s.time_s << " ("
                    << d.message << "); h =\n"
                    << s.problem.h.transpose();
      continue;
    }
    const Disagreement got = ComputeDisagreement(s.problem.r, d.h_I);
    const double scale = std::max(1.0, WrenchMagnitude(s.problem));
    const double err =
        std::max(std::abs(got.F_I - s.F_I_truth), std::abs(got.T_I - s.T_I_truth)) / scale;
    worst = std::max(worst, err);
    if (err > kBeamTolerance) {
      ++wrong;
      ADD_FAILURE() << run << ": opt F_I, T_I = " << got.F_I << ", " << got.T_I << " vs truth "
                    << s.F_I_truth << ", " << s.T_I_truth << " at t = " << s.time_s << "; h =\n"
                    << s.problem.h.transpose();
    }
  }
  std::printf("%s: %d/%zu samples with defined truth, opt failed on %d, wrong on %d, worst %.3g\n",
              run, defined, samples.size(), failed, wrong, worst);
}

TEST(BeamMethods, OptMatchesTruth) {
  WB_SKIP_UNLESS_METHOD("opt");
  ExpectOptMatches(Paper(), "paper");
  ExpectOptMatches(Disagreeing(), "squeeze 3 N + opposing torques 2 N m");
}

// The truth is undefined only where the injected opposing torques ([0.6 T, T]) meet
// opposite-sign y-forces (neither case (i) nor (ii) of beam_scene.hpp) whose torque l · min(|f_1y|,
// |f_2y|) could be traded against them by more than 5e-5 of the largest applied wrench norm (see
// beam_scene.hpp). Without torque injection it is defined on every sample. With the default
// trajectory the beam ends aligned with its motion, so in [0.6 T, T] the y-forces are residuals and
// that trade stays below the threshold: the truth is defined on every sample of the injected run
// too. Both the premise (the trade bound per sample) and the conclusion (no undefined sample) are
// asserted.
TEST(BeamScene, InjectedTruthDefinedEverywhere) {
  for (const Sample& s : Paper()) EXPECT_FALSE(std::isnan(s.F_I_truth)) << s.time_s;
  int undefined = 0;
  double worst_trade = 0.0;
  for (const Sample& s : Disagreeing()) {
    undefined += std::isnan(s.F_I_truth) ? 1 : 0;
    const Problem& p = s.problem;
    // Case (i): the y-forces share a sign. Case (ii): the torque contributions (r_i × f_i)_z and
    // t_iz all share the sign of t_oz. Either fixes the truth; only "neither" can be undefined.
    if (p.h(1, 0) * p.h(1, 1) >= 0.0) continue;
    const double c[4] = {p.r.col(0).cross(p.h.col(0).head<3>()).z(),
                         p.r.col(1).cross(p.h.col(1).head<3>()).z(), p.h(5, 0), p.h(5, 1)};
    const double t_oz = c[0] + c[1] + c[2] + c[3];
    if (std::all_of(std::begin(c), std::end(c), [&](double x) { return x * t_oz >= 0.0; })) {
      continue;
    }
    const double l = (p.r.col(1) - p.r.col(0)).norm();
    const double largest = std::max(p.h.col(0).norm(), p.h.col(1).norm());
    const double trade = l * std::min(std::abs(p.h(1, 0)), std::abs(p.h(1, 1))) / largest;
    worst_trade = std::max(worst_trade, trade);
    EXPECT_LE(trade, 5e-5) << "t = " << s.time_s;
  }
  std::printf("injected run: truth undefined on %d of %zu samples, worst trade %.3g\n", undefined,
              Disagreeing().size(), worst_trade);
  EXPECT_EQ(undefined, 0);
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

// Donner2018 Sec. V-B on VL: "internal force only occurs along the x-direction of the beam.
// Thus, F_I = 0 during pure rotation. However, the virtual linkage model essentially computes
// the axial force in the center of the beam and assigns its absolute value to F_I, which
// results in F_I ≠ 0 for load distributions α^d_fx,i ≠ 0.5", and it "interprets any applied
// torque along z as internal torque". With the effectors at ∓L on the beam's x-axis:
// - F_I = |τ| = ½ |f_1x − f_2x| on every sample (an identity of the method: round-off only);
// - pure rotation: the agents apply equal x-forces (α = 0.5), so F_I is the readings' axial
//   mismatch, below the scene's tolerance kBeamTolerance of the wrench scale (the paper's 0);
// - α^d = 0.8 plateau ([0.7 T, 0.75 T], pure translation, f_o along the beam): f_1x = 0.8 f_ox,
//   so F_I = 0.3 |f_ox|, asserted at half of that where |f_ox| ≥ 0.1 N (as in the load-share
//   test below);
// - T_I = ½ Σ ‖t_i‖ on every sample (the tensions act along the beam: no moment about the CoM),
//   non-zero in rotation, where G_M^+ with J_i* = I makes the agents apply t_iz = (J_o*⁻¹ t_o)_z.
// The null-space reading (eq. 28 of h − h_M, F_I_nullspace) adds the minimum-norm transverse
// forces f_I,iy = ±(t_1z + t_2z)/(2L) that compensate the applied moments, so in pure rotation
// it is |t_1z + t_2z|/(2L) (≈ 0.03 N here) up to the same axial mismatch.
TEST(BeamMethods, VirtualLinkageFollowsDonnerSecVB) {
  WB_SKIP_UNLESS_METHOD("virtual_linkage");
  std::unique_ptr<Method> vl = CreateMethod(BuiltinMethods(), "virtual_linkage", {});
  Decomposition d;
  double max_rotation_T = 0.0, max_compensation = 0.0;
  int plateau = 0;
  for (const Sample& s : Paper()) {
    const Problem& p = s.problem;
    ASSERT_EQ(vl->Decompose(p, &d), Status::kOk) << d.message;
    const double scale = std::max(1.0, WrenchMagnitude(p));
    const Disagreement own = MethodDisagreement(p.r, d);
    const Disagreement nullspace = ComputeDisagreement(p.r, d.h_I);
    const double axial = 0.5 * std::abs(p.h(0, 0) - p.h(0, 1));
    EXPECT_NEAR(own.F_I, axial, 1e-9 * scale) << "t = " << s.time_s;
    EXPECT_NEAR(own.T_I, 0.5 * (p.h.col(0).tail<3>().norm() + p.h.col(1).tail<3>().norm()),
                1e-9 * scale)
        << "t = " << s.time_s;
    if (InPureRotation(s.time_s)) {
      EXPECT_LE(own.F_I, kBeamTolerance * scale) << "t = " << s.time_s;
      max_rotation_T = std::max(max_rotation_T, own.T_I);
      const double L = 0.5 * (p.r(0, 1) - p.r(0, 0));
      const double compensation = std::abs(p.h(5, 0) + p.h(5, 1)) / (2.0 * L);
      max_compensation = std::max(max_compensation, compensation);
      EXPECT_NEAR(nullspace.F_I, compensation, axial + 1e-9 * scale) << "t = " << s.time_s;
    }
    const double f_ox = p.h(0, 0) + p.h(0, 1);
    if (s.time_s >= 0.7 * kT && s.time_s <= 0.75 * kT && std::abs(f_ox) >= 0.1) {
      ++plateau;
      EXPECT_GT(own.F_I, 0.15 * std::abs(f_ox)) << "t = " << s.time_s;
    }
  }
  // The effects are real, not round-off: 1e-3 is 10× the scene's tolerance.
  EXPECT_GT(max_rotation_T, 1e-3);
  EXPECT_GT(max_compensation, 1e-3);
  EXPECT_GT(plateau, 0);
}

// Donner2018 Sec. V-B-2: the load share α^d_fx,1 acts along the redundant beam axis, so
// "α_f,1 = α^d_fx,1 only during pure translation", and G† reports F_I ≠ 0 there whenever
// α^d_fx,1 ≠ 0.5. The beam ends aligned with its motion (initial heading −π/2, turn π/2), so
// during pure translation f_o lies along the beam axis. On the plateau α^d = 0.8
// ([0.7 T, 0.75 T]) the measured load share from the Bullet readings must be 0.8; it deviates
// by the readings' effector-inertia residual relative to the axial force (< 1e-4 of the scale
// against an axial force of ~1 N: 1e-3 absolute). After the ramp back ([0.86 T, 0.9 T]) it is
// 0.5 and G† is exact again.
TEST(BeamMethods, LoadShareActsAlongTheBeamDuringTranslation) {
  const auto pinv = RunMethod("pinv", Paper());
  MeasureSettings settings;
  Eigen::VectorXd alpha_f(2), alpha_t(2);
  int plateau = 0, equal = 0;
  for (std::size_t k = 0; k < Paper().size(); ++k) {
    const Sample& s = Paper()[k];
    const Problem& p = s.problem;
    const bool on_plateau = s.time_s >= 0.7 * kT && s.time_s <= 0.75 * kT;
    const bool back_to_half = s.time_s >= 0.86 * kT && s.time_s <= 0.9 * kT;
    if (!on_plateau && !back_to_half) continue;
    const Vector3d f_o = p.h.col(0).head<3>() + p.h.col(1).head<3>();
    // Where f_o passes through zero (the translation's deceleration against friction) the
    // shares are ill-defined: only |f_o,x| ≥ 0.1 N (a tenth of the typical axial load) counts.
    if (std::abs(f_o.x()) < 0.1) continue;
    // The object force lies along the beam axis (x of {o}): |f_oy| ≤ 1e-3 |f_ox|.
    EXPECT_LE(std::abs(f_o.y()), 1e-3 * std::abs(f_o.x())) << "t = " << s.time_s;
    LoadShares(p.r, p.h, settings, alpha_f, alpha_t);
    if (on_plateau) {
      ++plateau;
      EXPECT_NEAR(alpha_f(0), 0.8, 1e-3) << "t = " << s.time_s;
      // G† splits f_o equally: f_I,1 = −f_I,2 = f_1 − f_o/2 = 0.3 f_o, so F_I = ½ Σ ‖f_I,i‖
      // = 0.3 |f_o,x| by eq. 28. Asserted at half of that.
      EXPECT_GT(pinv[k].F_I, 0.15 * std::abs(f_o.x())) << "t = " << s.time_s;
    } else {
      ++equal;
      EXPECT_NEAR(alpha_f(0), 0.5, 1e-3) << "t = " << s.time_s;
      EXPECT_LE(pinv[k].F_I, kBeamTolerance * std::max(1.0, WrenchMagnitude(p)));
    }
  }
  std::printf("load share windows: %d plateau and %d equal-share samples\n", plateau, equal);
  EXPECT_GE(plateau, 25);
  EXPECT_GE(equal, 10);
}

// erhart_hirche is given each effector's own commanded acceleration (beam_scene.hpp,
// "Commanded accelerations"). With rigid couplings its internal wrench is then the
// inertia-weighted split of the measured wrenches, h − M Gᵀ(G M Gᵀ)⁻¹ G h (the algebra of the
// cooperative_arms header), in continuous time. Bullet enforces the couplings at velocity
// level once per step, so the readings carry an O(dt) discretisation error of the rigid
// accelerations: the test asserts first-order convergence (halving dt halves the deviation,
// within ±20 %) and four-digit agreement at the default step. Fed the beam's rigid
// acceleration, as before, erhart_hirche reported h_I ≡ 0 and this failed by the full squeeze.
TEST(BeamMethods, ErhartHircheConvergesToTheInertiaWeightedSplit) {
  auto deviation = [](const std::string& dt) {
    auto scene = MakeScene("beam", {{"squeeze_N", "3"}, {"opposing_torque_Nm", "2"}, {"dt_s", dt}});
    const auto samples = RecordAll(*scene);
    const auto eh = RunMethodInternal("erhart_hirche", samples);
    const auto iw = RunMethodInternal("inertia_weighted", samples);
    double worst = 0.0;
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const double scale = std::max(1.0, WrenchMagnitude(samples[k].problem));
      worst = std::max(worst, (eh[k] - iw[k]).cwiseAbs().maxCoeff() / scale);
    }
    return worst;
  };
  const double coarse = deviation("0.001"), fine = deviation("0.0005");
  EXPECT_LE(coarse, 1e-4);
  EXPECT_GE(fine / coarse, 0.4);
  EXPECT_LE(fine / coarse, 0.6);
}

// The squeeze lies in Ker(G), so the beam moves as without it (the runs agree to the round-off
// the controllers damp), the readings differ by exactly the squeeze, and erhart_hirche's h_I,
// linear in the commands, differs by it too: f_I,1x − f_I,1x(no squeeze) = +3 N, f_I,2x: −3 N,
// and by the opposing torques ±2 N m after 0.6 T.
TEST(BeamMethods, ErhartHircheSeesTheInjectedSqueeze) {
  const auto& with = Disagreeing();
  const auto& without = Paper();
  ASSERT_EQ(with.size(), without.size());
  const auto a = RunMethodInternal("erhart_hirche", with);
  const auto b = RunMethodInternal("erhart_hirche", without);
  double worst = 0.0;
  for (std::size_t k = 0; k < with.size(); ++k) {
    Wrenches injected = Wrenches::Zero(6, 2);
    injected(0, 0) = 3.0;
    injected(0, 1) = -3.0;
    if (with[k].time_s > 0.6 * kT + 1e-9) {
      injected(5, 0) = 2.0;
      injected(5, 1) = -2.0;
    }
    worst = std::max(worst, (a[k] - b[k] - injected).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, 1e-9);
}

}  // namespace
}  // namespace wb::testing
