/// \file
/// The grasp scene: the fingers hold, lift and turn the cylinder through Bullet contacts
/// without slipping, and the contact readings carry the commanded grip.

#include "framework/core/grasp.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "framework/core/skew.hpp"
#include "scenes/grasp/grasp_scene.hpp"
#include "tests/scenes/scene_test_util.hpp"

namespace wb::testing {
namespace {

TEST(GraspScene, HoldsLiftsAndTurns) {
  struct Run {
    const char* scenario;
    int n;
    const char* rule;
    double mass_kg;
  };
  const Run runs[] = {{"symmetric", 3, "min_norm", 0.3}, {"asymmetric", 3, "min_norm", 0.3},
                      {"symmetric", 4, "min_norm", 0.3}, {"symmetric", 6, "min_norm", 0.3},
                      {"symmetric", 4, "weighted", 1.0}, {"symmetric", 6, "leader", 1.0}};
  for (const auto& [scenario, n, rule, mass_kg] : runs) {
    auto scene = MakeScene("grasp", {{"scenario", scenario},
                                     {"fingers", std::to_string(n)},
                                     {"load_rule", rule},
                                     {"object_mass_kg", std::to_string(mass_kg)}});
    const auto v = RecordAll(*scene);
    ASSERT_EQ(v.size(), 200u);
    ASSERT_EQ(v.front().problem.n(), n);
    double max_slip = 0.0, max_grip_err = 0.0;
    for (const Sample& s : v) {
      const Problem& p = s.problem;
      for (int i = 0; i < n; ++i) {
        // Contact stays at the CoM plane on the cylinder side.
        max_slip = std::max(max_slip, std::abs(p.r(2, i) - 0.01));
        const Vector3d normal = -Vector3d(p.r(0, i), p.r(1, i), 0).normalized();
        // Normal component of the reading vs the commanded grip (the manipulation share has
        // no normal part for vertical loads and turns about the axis).
        if (s.h_I_truth.cols() == n) {
          max_grip_err = std::max(max_grip_err, std::abs(p.h.col(i).head<3>().dot(normal) -
                                                         s.h_I_truth.col(i).head<3>().norm()));
        }
      }
    }
    std::printf(
        "%s, n = %d, %s: max |contact z - z_c| %.3g m, max |normal reading - grip| %.3g N\n",
        scenario, n, rule, max_slip, max_grip_err);
    // No slip: the contacts stay within 1 mm of the commanded height (measured ~1e-4 m).
    EXPECT_LT(max_slip, 1e-3) << scenario;
    // The readings carry the grip: a coarse physics check that a contact's normal reading
    // stays within 20% of its 5 N grip (measured 0.46, 0.02, 0.47 N for n = 3, 4, 6: one-sample
    // spikes of one contact while its manifold points change during the turn, which 4× the
    // solver iterations do not remove). Their effect on the decompositions is bounded in the
    // method tests through the paired ideal-sensor recording.
    EXPECT_LT(max_grip_err, 1.0) << scenario << " n = " << n;
    // Lifted: the final vertical speed is ~0 and the weight is carried: Σ f_z ≈ m_o g.
    double fz = 0.0;
    for (int i = 0; i < n; ++i) fz += v.back().problem.h.col(i).head<3>().z();
    EXPECT_NEAR(fz, mass_kg * 9.81, 0.05 * mass_kg * 9.81) << scenario << " " << rule;
    if (std::string(scenario) == "symmetric") {
      EXPECT_NEAR(v.back().F_I_truth, 0.5 * n * 5.0, 1e-9);  // ½ Σ g_i, g_i = 5 N
    } else {
      EXPECT_TRUE(std::isnan(v.back().F_I_truth));
    }
  }
}

// The rules of the truth test: (load_rule, fingers, object mass [kg]).
struct RuleCase {
  const char* rule;
  int fingers;
  const char* mass_kg;
};
constexpr RuleCase kRuleCases[] = {{"min_norm", 3, "0.3"}, {"min_norm", 6, "1.0"},
                                   {"weighted", 4, "1.0"}, {"weighted", 6, "1.0"},
                                   {"leader", 4, "1.0"},   {"leader", 6, "1.0"}};

// With ideal sensors (the commanded finger forces at the nominal contacts) the truth must be
// Donner2018's plausible decomposition exactly. Checked here from the sample alone, without the
// scene's construction: (i) G h_I = 0 and f_M,i = f_i − f_I,i is plausible (19)–(21); (ii) a
// dual certificate: unit vectors u_i = λ + μ × r_i with f_M,i = ‖f_M,i‖ u_i for a common (λ, μ)
// (fitted by least squares to the directions of the f_M,i), ‖λ + μ × r_i‖ ≤ 1 for a zero share.
// Then every split h_M' with G h_M' = G h has Σ‖f'_M,i‖ ≥ Σ f'_M,i·u_i = λ·F + μ·T =
// Σ‖f_M,i‖, so f_M minimises J [Donner2018 eq. 17, s = 0; t_M = 0 by (21) as t_i = 0]; and
// ‖f_M,i‖ = f_i·u_i (the boundary of (19)) makes it the only plausible minimiser (header).
// Tolerance: the commanded forces are O(10) N built with O(10) rounded operations each, so
// every identity holds to ~1e-13 of the force scale; 1e-9 of it leaves that margin and is still
// 10⁶ times below the smallest departure that matters (a 1 mN share off its helix direction).
TEST(GraspScene, TruthIsThePlausibleDecompositionOfTheCommand) {
  for (const RuleCase& rc : kRuleCases) {
    auto scene = MakeScene("grasp", {{"load_rule", rc.rule},
                                     {"fingers", std::to_string(rc.fingers)},
                                     {"object_mass_kg", rc.mass_kg},
                                     {"sensor", "command"}});
    const auto v = RecordAll(*scene);
    ASSERT_EQ(v.size(), 200u) << rc.rule;
    int with_truth = 0;
    double worst_fit = 0.0, worst_plaus = 0.0, worst_balance = 0.0, worst_gap = 0.0;
    for (const Sample& s : v) {
      if (!std::isfinite(s.F_I_truth)) continue;
      ++with_truth;
      const Problem& p = s.problem;
      const Eigen::Index n = p.n();
      double scale = 0.0;
      for (Eigen::Index i = 0; i < n; ++i) scale += p.h.col(i).head<3>().norm();
      const double tol = 1e-9 * scale;
      Vector3d sum_f = Vector3d::Zero(), sum_t = Vector3d::Zero();
      Eigen::MatrixXd A(3 * n, 6);  // u_i = λ + μ × r_i = [I, −S(r_i)] [λ; μ]
      Eigen::VectorXd u(3 * n);
      std::vector<bool> zero(static_cast<std::size_t>(n));
      double cost = 0.0;
      for (Eigen::Index i = 0; i < n; ++i) {
        const Vector3d r = p.r.col(i), f = p.h.col(i).head<3>();
        const Vector3d f_I = s.h_I_truth.col(i).head<3>(), f_M = f - f_I;
        EXPECT_EQ(s.h_I_truth.col(i).tail<3>().norm(), 0.0);
        sum_f += f_I;
        sum_t += r.cross(f_I);
        // (19) ‖f_M‖² ≤ fᵀ f_M, (20) ‖r × f_M‖² ≤ (r × f)ᵀ (r × f_M), each relative to the
        // square of its applied vector (the scale of the rounding in both sides).
        worst_plaus = std::max(worst_plaus, (f_M.squaredNorm() - f.dot(f_M)) / f.squaredNorm());
        worst_plaus =
            std::max(worst_plaus, (r.cross(f_M).squaredNorm() - r.cross(f).dot(r.cross(f_M))) /
                                      r.cross(f).squaredNorm());
        A.block<3, 3>(3 * i, 0).setIdentity();
        A.block<3, 3>(3 * i, 3) = -Skew(r);
        zero[static_cast<std::size_t>(i)] = f_M.norm() <= tol;
        u.segment<3>(3 * i) =
            zero[static_cast<std::size_t>(i)] ? Vector3d::Zero() : Vector3d(f_M.normalized());
        cost += f_M.norm();
      }
      worst_balance = std::max({worst_balance, sum_f.norm(), sum_t.norm() / 0.04});
      // Fit (λ, μ) on the fingers with a share only.
      Eigen::MatrixXd Aw = A;
      for (Eigen::Index i = 0; i < n; ++i) {
        if (zero[static_cast<std::size_t>(i)]) Aw.middleRows(3 * i, 3).setZero();
      }
      const Vector6d lm = Aw.colPivHouseholderQr().solve(u);
      const Eigen::VectorXd fit = A * lm;
      Vector6d Gh = Vector6d::Zero();
      for (Eigen::Index i = 0; i < n; ++i) {
        const Vector3d ui = fit.segment<3>(3 * i);
        if (zero[static_cast<std::size_t>(i)]) {
          worst_fit = std::max(worst_fit, ui.norm() - 1.0);
        } else {
          worst_fit = std::max(worst_fit, (ui - u.segment<3>(3 * i)).norm());
        }
        Gh.head<3>() += p.h.col(i).head<3>();
        Gh.tail<3>() += p.r.col(i).cross(Vector3d(p.h.col(i).head<3>()));
      }
      // Dual bound λ·F + μ·T equals the cost of the truth's split.
      worst_gap = std::max(worst_gap, std::abs(lm.dot(Gh) - cost) / scale);
      EXPECT_LE(worst_plaus, 1e-9) << rc.rule << " at t = " << s.time_s;
      EXPECT_LE(worst_balance, tol) << rc.rule << " at t = " << s.time_s;
    }
    std::printf(
        "%s, n = %d: %d of %zu samples with truth; max relative plausibility excess %.2g, |G h_I| "
        "%.2g N, "
        "certificate misfit %.2g, relative duality gap %.2g\n",
        rc.rule, rc.fingers, with_truth, v.size(), worst_plaus, worst_balance, worst_fit,
        worst_gap);
    // Every sample has a truth: the rule's shares stay positive and the lift keeps F_z > 0.
    EXPECT_EQ(with_truth, static_cast<int>(v.size())) << rc.rule;
    EXPECT_LE(worst_fit, 1e-9) << rc.rule;  // unit vectors: relative by construction
    EXPECT_LE(worst_gap, 1e-9) << rc.rule;
  }
}

TEST(GraspScene, RulesAreValidated) {
  // Three contacts: the moment balance fixes the shares, so only min_norm is possible.
  EXPECT_THROW(MakeScene("grasp", {{"load_rule", "weighted"}}), InputError);
  EXPECT_THROW(MakeScene("grasp", {{"load_rule", "leader"}, {"scenario", "asymmetric"}}),
               InputError);
  // A leader share so large that another finger would pull.
  EXPECT_THROW(
      MakeScene("grasp", {{"load_rule", "leader"}, {"fingers", "6"}, {"leader_share", "0.6"}}),
      InputError);
  EXPECT_NO_THROW(MakeScene("grasp", {{"load_rule", "leader"}, {"fingers", "4"}}));
  // The nominal weights balance about the axis and sum to one.
  GraspScene::Params params;
  params.fingers = 6;
  for (const char* rule : {"min_norm", "weighted", "leader"}) {
    params.load_rule = rule;
    const Eigen::VectorXd w = GraspScene::NominalWeights(params);
    Eigen::Vector2d moment = Eigen::Vector2d::Zero();
    for (int i = 0; i < 6; ++i) {
      moment += w(i) * Eigen::Vector2d(std::cos(i * std::numbers::pi / 3.0),
                                       std::sin(i * std::numbers::pi / 3.0));
    }
    EXPECT_NEAR(w.sum(), 1.0, 1e-15) << rule;
    EXPECT_LE(moment.norm(), 1e-15) << rule;
    EXPECT_GE(w.minCoeff(), 0.0) << rule;
  }
  params.load_rule = "leader";
  EXPECT_EQ(GraspScene::NominalWeights(params)(0), 0.35);
}

TEST(GraspScene, RejectsInvalidFingerCounts) {
  EXPECT_THROW(MakeScene("grasp", {{"scenario", "asymmetric"}, {"fingers", "4"}}), InputError);
  EXPECT_THROW(MakeScene("grasp", {{"fingers", "2"}}), InputError);
  // 12 spheres of 1 cm on a 4 cm cylinder overlap (circle of 0.05 m radius: 2.6 cm apart).
  EXPECT_THROW(MakeScene("grasp", {{"fingers", "12"}, {"finger_radius_m", "0.015"}}), InputError);
}

}  // namespace
}  // namespace wb::testing
