/// \file
/// The four-UR5 plate scene [Verginis Sec. IV]: reachability of the trajectory, the flange
/// sensors, and the paper's qualitative results (Figs. 3–9) in Bullet.

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "framework/catalog.hpp"
#include "scenes/ur5_plate/ur5_model.hpp"
#include "scenes/ur5_plate/ur5_plate_layout.hpp"
#include "tests/scenes/scene_test_util.hpp"

namespace wb::testing {
namespace {

// Sample::signals order (ur5_plate_scene.cpp).
enum { kTau = 0, kEp, kEo, kEv, kHint, kEint, kDrift };

using Params = std::vector<std::pair<std::string, std::string>>;

// Several simulated seconds of four arms take ~1 s each in Release and 10–20× that under
// ASan+UBSan; the studies skip there (the model, sensor and Fig. 9 tests run the same code).
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

std::vector<Sample> RunScene(const std::string& scenario, const std::string& kv, double duration,
                             Params extra = {}) {
  Params p = {{"scenario", scenario},
              {"kv_scale_per_s", kv},
              {"duration_s", std::to_string(duration)},
              {"sample_period_s", "0.01"},
              // 30 sequential-impulse iterations instead of 100 halve the run time; the welds'
              // drift stays ~5e-5 m either way and the control does not read the sensors.
              {"solver_iterations", "30"}};
  for (auto& e : extra) {
    auto it = std::find_if(p.begin(), p.end(), [&](const auto& x) { return x.first == e.first; });
    if (it != p.end()) {
      it->second = e.second;
    } else {
      p.push_back(e);
    }
  }
  auto scene = MakeScene("ur5_plate", p);
  return RecordAll(*scene);
}

/// Largest value of signal `s` for t in [t0, t1].
double MaxOver(const std::vector<Sample>& v, int s, double t0, double t1) {
  double m = 0.0;
  for (const Sample& x : v) {
    if (x.time_s >= t0 && x.time_s <= t1) m = std::max(m, x.signals[static_cast<std::size_t>(s)]);
  }
  return m;
}

/// Mean of signal `s` for t in [t0, t1].
double MeanOver(const std::vector<Sample>& v, int s, double t0, double t1) {
  double sum = 0.0;
  int n = 0;
  for (const Sample& x : v) {
    if (x.time_s >= t0 && x.time_s <= t1) {
      sum += x.signals[static_cast<std::size_t>(s)];
      ++n;
    }
  }
  return n > 0 ? sum / n : 0.0;
}

// Every arm follows the plate along the whole trajectory (one period of η_d, 4π s) by
// continuation of the inverse kinematics, and stays away from singularities: the smallest
// singular value of its geometric Jacobian (m/rad mixed, as Yoshikawa's measure) and the
// manipulability √det(J Jᵀ) are bounded away from zero.
TEST(Ur5PlateScene, TrajectoryIsReachableAwayFromSingularities) {
  const ur5::Model model(Vector3d(0, 0, -9.81));
  const ur5plate::Layout layout = ur5plate::MakeLayout(model, 0.5, -0.3);
  double sigma_min = 1e9, manip_min = 1e9, max_step = 0.0;
  for (int i = 0; i < 4; ++i) {
    ur5::JointVector q = layout.q0[static_cast<std::size_t>(i)];
    for (double t = 0.0; t <= 4 * M_PI; t += 0.02) {
      const ur5plate::Desired d = ur5plate::DesiredMotion(t);
      ur5::JointVector q_next;
      ASSERT_TRUE(ur5plate::PlateIk(model, layout, i, d.R, d.p, q, &q_next))
          << "arm " << i << " t " << t;
      max_step = std::max(max_step, (q_next - q).cwiseAbs().maxCoeff());
      q = q_next;
      ur5::Kinematics k;
      model.Compute(q, ur5::JointVector::Zero(), &k);
      sigma_min = std::min(sigma_min, Eigen::JacobiSVD<Matrix6d>(k.J).singularValues()(5));
      manip_min = std::min(manip_min, ur5::Manipulability(k.J));
    }
  }
  std::printf(
      "along 4 pi s: min sigma_min(J) %.3f, min manipulability %.4f, max joint step "
      "%.3f rad per 0.02 s\n",
      sigma_min, manip_min, max_step);
  // Continuation stays on one branch (steps ≪ 1 rad) and σ_min ≥ 0.15 (the UR5's σ_min in
  // its usual working poses is 0.2–0.4; at a wrist or elbow singularity it is 0).
  EXPECT_LT(max_step, 0.1);
  EXPECT_GT(sigma_min, 0.15);
  EXPECT_GT(manip_min, 1e-3);
}

// The welds carry the plate: only they and gravity act on it, so Σ f_i = m_o (a_o − g) (norms,
// as the sensors read in {o}); the welds hold to < 1e-4 m; the scene has a reference (eq. 11)
// and no truth; runs are bit-identical.
TEST(Ur5PlateScene, FlangeSensorsCarryThePlate) {
  // The default 100 solver iterations: this test measures the sensors.
  const Params p = {{"sample_period_s", "0.001"}, {"solver_iterations", "100"}};
  const auto a = RunScene("g2", "7", 0.3, p);
  const auto b = RunScene("g2", "7", 0.3, p);
  ASSERT_EQ(a.size(), 300u);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) ASSERT_EQ(a[k].problem.h, b[k].problem.h);
  const Vector3d g(0, 0, -9.81);
  double worst = 0.0, drift = 0.0;
  for (std::size_t k = 1; k < a.size(); ++k) {
    const double dt = a[k].time_s - a[k - 1].time_s;
    // Twist in {o}; the frame turns by |ω| dt ≲ 1e-4 rad per step, negligible here.
    const Vector3d acc = (a[k].problem.linear_velocity - a[k - 1].problem.linear_velocity) / dt;
    Vector3d resultant = Vector3d::Zero();
    for (int i = 0; i < 4; ++i) resultant += a[k].problem.h.col(i).template head<3>();
    worst = std::max(worst, std::abs(resultant.norm() - 0.5 * (acc - g).norm()));
    drift = std::max(drift, a[k].signals[kDrift]);
    EXPECT_TRUE(std::isnan(a[k].F_I_truth));
    EXPECT_TRUE(std::isfinite(a[k].F_I_reference));
    EXPECT_EQ(a[k].problem.commanded_acceleration.cols(), 4);
    EXPECT_TRUE(a[k].problem.has_inertias());
  }
  std::printf("| ||sum f_i|| - m_o ||a - g|| | <= %.2e N; weld drift <= %.2e m\n", worst, drift);
  // The sensed impulses are those the step applied; the solver's drift correction of the
  // welds' ~5e-5 m error adds a few mN (the same with 30 or 100 iterations: 6.1e-3 N), so
  // 1e-2 N of a 4.9 N load.
  EXPECT_LT(worst, 1e-2);
  EXPECT_LT(drift, 1e-4);
  const SceneInfo& info = FindScene(BuiltinScenes(), "ur5_plate")->info;
  EXPECT_FALSE(info.reference.empty());
  EXPECT_EQ(info.signals.size(), a[0].signals.size());
}

// Figs. 3–4 (K_v1 = 7 diag(1,1,1,5,5,5)): all three distributions track; only G*_1 keeps the
// eq. 11 internal wrench at zero and it needs the least torque. With Bullet's arms matching the
// controller's model, the object's closed loop ė_v = −K_v e_v − K_x e_x (Verginis eq. 17) does
// not depend on G*, so the errors of the three runs coincide: the e_v oscillations the paper
// sees for G*_2, G*_3 do not appear (see the README's ur5_plate notes).
TEST(Ur5PlateScene, Fig3And4AllTrackOnlyG1IsInternalForceFree) {
  if (kSanitized) GTEST_SKIP() << "6 simulated s: minutes under the sanitizers";
  const double T = 2.0;
  const auto g1 = RunScene("g1", "7", T), g2 = RunScene("g2", "7", T), g3 = RunScene("g3", "7", T);
  ASSERT_EQ(g1.size(), 200u);
  const double hint1 = MaxOver(g1, kHint, 0, T), hint2 = MaxOver(g2, kHint, 0, T),
               hint3 = MaxOver(g3, kHint, 0, T);
  const double tau1 = MeanOver(g1, kTau, 0, T), tau2 = MeanOver(g2, kTau, 0, T),
               tau3 = MeanOver(g3, kTau, 0, T);
  double ev_diff = 0.0;
  for (std::size_t k = 0; k < g1.size(); ++k) {
    ev_diff = std::max({ev_diff, std::abs(g1[k].signals[kEv] - g2[k].signals[kEv]),
                        std::abs(g1[k].signals[kEv] - g3[k].signals[kEv])});
  }
  std::printf(
      "K_v1, %.0f s: max |h_int| g1 %.2e g2 %.3f g3 %.3f; mean |tau| g1 %.3f g2 %.3f "
      "g3 %.3f N m; |e_p| in [1.5, 2] s g1 %.2e m, e_o %.2e; max |e_v| difference "
      "between distributions %.2e\n",
      T, hint1, hint2, hint3, tau1, tau2, tau3, MaxOver(g1, kEp, 1.5, T), MaxOver(g1, kEo, 1.5, T),
      ev_diff);
  for (const auto* run : {&g1, &g2, &g3}) {
    // Tracking: the plate starts at rest while v_d(0) ≠ 0; ‖e_p‖ < 1e-3 m after 1.5 s (the
    // modes of s² + 7 s + 60 decay as e^{−3.5 t}). e_o < 1e-4 (0.8°): with k_R = 0.06 the
    // orientation has almost no stiffness (time constant K_v/k_R ≈ 10³ s), so the start's
    // ω error leaves an offset ≈ ‖ω_d(0)‖/35 ≈ 4e-3 rad, e_o ≈ 8e-6.
    EXPECT_LT(MaxOver(*run, kEp, 1.5, T), 1e-3);
    EXPECT_LT(MaxOver(*run, kEo, 1.5, T), 1e-4);
  }
  // G*_1: zero by Thm. 2 up to the round-off of the 24 × 24 algebra (~1e-14 N).
  EXPECT_LT(hint1, 1e-9);
  // G*_2, G*_3 ignore the arms' inertias: internal wrenches of the order of the load.
  EXPECT_GT(hint2, 0.1);
  EXPECT_GT(hint3, 0.1);
  // G*_1 needs the least torque (Fig. 4). The arms' own gravity dominates ‖τ‖ (~42 N m), so
  // the differences are small but systematic.
  EXPECT_LT(tau1, tau2);
  EXPECT_LT(tau1, tau3);
  // The errors coincide (same closed loop) up to the welds' solver tolerance.
  EXPECT_LT(ev_diff, 1e-4);
}

// Fig. 9 [Verginis Corollary 2, eq. 18]: with a random desired internal wrench h_int,d ∈
// null(G), G*_1 achieves h_int = h_int,d (‖e_int‖ ≈ 0) and G*_2 does not.
TEST(Ur5PlateScene, Fig9InternalWrenchTrackingNeedsG1) {
  const double T = 1.0;
  const Params demand = {{"internal_demand_N", "5"}};
  const auto g1 = RunScene("g1", "7", T, demand), g2 = RunScene("g2", "7", T, demand);
  const double e1 = MeanOver(g1, kEint, 0, T), e2 = MeanOver(g2, kEint, 0, T);
  const double h1 = MeanOver(g1, kHint, 0, T);
  std::printf("Fig. 9, K_v1: mean |e_int| g1 %.2e, g2 %.3f; mean |h_int| g1 %.3f\n", e1, e2, h1);
  EXPECT_GT(h1, 1.0);   // the demand is there (5 N amplitudes, projected onto null(G))
  EXPECT_LT(e1, 1e-9);  // Corollary 2: exact up to round-off
  EXPECT_GT(e2, 0.1);   // G*_2's (I − G*_2 G) h_int,d is not h_int,d in the M metric
}

/// max ‖e_v‖ over [t1 − 1, t1] divided by max over [t0 − 1, t0]: > 1 for a growing envelope.
double EnvelopeGrowth(const std::vector<Sample>& v, double t0, double t1) {
  return MaxOver(v, kEv, t1 - 1, t1) / MaxOver(v, kEv, t0 - 1, t0);
}

// Figs. 5–8 (K_v2 = 7.25 diag(1,1,1,5,5,5)). "Unstable" = a growing envelope of ‖e_v‖: its
// maximum over [3, 4] s more than 1.5 × that over [1, 2] s.
// With the paper's numbers and a controller updated every 1 ms step, all three distributions
// stay stable in Bullet (the closed loop eq. 17 does not depend on G* when the arm model is
// exact). Deviation, the smallest change that shows the paper's K_v1-stable / K_v2-unstable
// split: the controller as a sampled-data loop, torques held for 56 ms (V-REP's default
// simulation step is 50 ms). Then e_v(k+1) ≈ (1 − K_v T) e_v(k) on the rotational axes, stable
// iff K_v T < 2: 35 × 0.056 = 1.96 (K_v1) stable, 36.25 × 0.056 = 2.03 (K_v2) unstable, for
// every G*, G*_1 included: the distribution does not decide stability here.
TEST(Ur5PlateScene, Fig5To8InstabilityIsTheSampledVelocityLoop) {
  if (kSanitized) GTEST_SKIP() << "16 simulated s: minutes under the sanitizers";
  const double T = 4.0;
  const auto paper_g2 = RunScene("g2", "7.25", T);
  const Params held = {{"control_period_s", "0.056"}};
  const auto kv1_g1 = RunScene("g1", "7", T, held), kv2_g1 = RunScene("g1", "7.25", T, held),
             kv2_g2 = RunScene("g2", "7.25", T, held);
  const double paper = EnvelopeGrowth(paper_g2, 2, T), s1 = EnvelopeGrowth(kv1_g1, 2, T),
               u1 = EnvelopeGrowth(kv2_g1, 2, T), u2 = EnvelopeGrowth(kv2_g2, 2, T);
  std::printf(
      "|e_v| envelope growth [3,4] s / [1,2] s: K_v2 g2 at 1 ms %.3f; held 56 ms: K_v1 "
      "g1 %.3f, K_v2 g1 %.3f, K_v2 g2 %.3f (max |e_v| in [3,4] s %.3g, %.3g, %.3g)\n",
      paper, s1, u1, u2, MaxOver(kv1_g1, kEv, 3, T), MaxOver(kv2_g1, kEv, 3, T),
      MaxOver(kv2_g2, kEv, 3, T));
  EXPECT_LT(paper, 1.0);  // the paper's setting: stable here (decaying envelope)
  EXPECT_LT(s1, 1.0);     // K_v1 held: stable
  EXPECT_GT(u1, 1.5);     // K_v2 held: growing, G*_1 too
  EXPECT_GT(u2, 1.5);
}

}  // namespace
}  // namespace wb::testing
