/// \file
/// Tests of `opt` [Donner2018 eq. 17–21]: the conic line search, the paper's known answers
/// (Fig. 2, walker turning, Proposition 2), the ipm/ipopt cross-check on seeded random
/// instances, hostile inputs, allocation-freedom and warm starts.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "framework/core/grasp.hpp"
#include "framework/core/measures.hpp"
#include "framework/params.hpp"
#include "methods/optimization/opt_method.hpp"
#include "methods/optimization/socp_ipm.hpp"
#include "tests/support/allocation_counter.hpp"
#include "tests/support/canonical_problems.hpp"
#include "tests/support/invariants.hpp"
#include "tests/support/opt_certificate.hpp"

namespace wb {
namespace {

using testing::MakeProblem;

OptMethod::Params MakeParams(int s, double w, const char* backend = "ipm") {
  OptMethod::Params p;
  p.s = s;
  p.w = w;
  p.backend = backend;
  return p;
}

double Sigma(const Problem& p) {
  double sigma = 0.0;
  for (Eigen::Index i = 0; i < p.n(); ++i) {
    const Vector3d f = p.h.col(i).head<3>();
    sigma = std::max({sigma, f.norm(), p.h.col(i).tail<3>().norm(), p.r.col(i).cross(f).norm()});
  }
  return sigma;
}

// Checks a decomposition's certificate: ok, invariants, plausibility, and the independent
// re-check of (18)–(21) and optimality for weights (s, w) (opt_certificate.hpp).
void ExpectCertified(const Problem& p, const Decomposition& d, int s, double w, double tol = 1e-8) {
  ASSERT_EQ(d.status, Status::kOk) << d.message;
  EXPECT_TRUE(testing::SatisfiesDecompositionInvariants(p, d));
  EXPECT_LE(PlausibilityViolation(p.r, p.h, d.h_M), tol * std::max(Sigma(p), 1e-300));
  EXPECT_TRUE(testing::PassesOptRecheck(p, d, s, w)) << "s=" << s << " w=" << w;
}

// The independent re-check on the random families (opt_certificate.hpp): (18)–(21) for every
// answer, and its lower bound proves optimality for s = 0. For s = 1 the bound's multipliers
// (the subgradient ξ of ‖S(r_i) f_M,i‖, badly scaled next to 1 − w = 1e-6) are reconstructed
// too loosely on ~6 % of these instances (17 of the 270 s = 1 instances of
// IpmAloneSolvesSeededFamilies' mixed family exceed 1e-6), so optimality rests there on the
// ipm's gap and the Ipopt cross-check.
void ExpectRechecked(const Problem& p, const Decomposition& d, int s, double w) {
  const testing::OptRecheck check = testing::RecheckOptAnswer(p, d.h_M, s, w);
  EXPECT_LE(check.equality, testing::kOptRecheckTolerance);
  EXPECT_LE(check.ball, testing::kOptRecheckTolerance);
  if (s == 0) {
    EXPECT_LE(std::abs(check.gap), testing::kOptRecheckTolerance)
        << "J " << check.cost << " lower bound " << check.lower_bound;
  }
}

TEST(SocMaxStep, MatchesBisection) {
  std::mt19937_64 rng(7);  // seed 7
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    Eigen::Vector4d x(0, g(rng), g(rng), g(rng));
    x(0) = x.tail<3>().norm() + std::abs(g(rng)) + 1e-3;
    const Eigen::Vector4d d(3 * g(rng), 3 * g(rng), 3 * g(rng), 3 * g(rng));
    const double step = SocMaxStep(x, d, 1e6);
    auto inside = [&](double a) {
      const Eigen::Vector4d y = x + a * d;
      return y(0) >= y.tail<3>().norm();
    };
    if (step >= 1e6) {
      EXPECT_TRUE(inside(1e6));
      continue;
    }
    EXPECT_TRUE(inside(step * (1 - 1e-9)));
    EXPECT_FALSE(inside(step * (1 + 1e-6)));
  }
}

// [Donner2018 Fig. 2] case (1): f = (2, 0) at x = ∓0.5 m gives zero internal force.
TEST(Opt, DonnerFig2Case1) {
  for (const char* backend : {"ipm", "ipopt"}) {
    OptMethod m(MakeParams(0, 0.5, backend));
    const Problem p = testing::DonnerFig2(2, 0);
    Decomposition d;
    m.Decompose(p, &d);
    ExpectCertified(p, d, 0, 0.5);
    EXPECT_NEAR(d.h_I.cwiseAbs().maxCoeff(), 0.0, 1e-8) << backend;
  }
}

// [Donner2018 Fig. 2] case (3): f = (3, −1) gives f_I = ±1.
TEST(Opt, DonnerFig2Case3) {
  for (const char* backend : {"ipm", "ipopt"}) {
    for (int s : {0, 1}) {
      OptMethod m(MakeParams(s, 0.5, backend));
      const Problem p = testing::DonnerFig2(3, -1);
      Decomposition d;
      m.Decompose(p, &d);
      ExpectCertified(p, d, s, 0.5);
      EXPECT_NEAR(d.h_I(0, 0), 1.0, 1e-6) << backend;
      EXPECT_NEAR(d.h_I(0, 1), -1.0, 1e-6) << backend;
      EXPECT_NEAR(d.h_M(0, 1), 0.0, 1e-6) << backend;
    }
  }
}

// [Donner2018 Sec. V-A] walker turning: force by agent 1 at r_1 = (−0.5, 0, 0), pure torque by
// agent 2 at the CoM, no opposition ⇒ F_I = T_I = 0.
TEST(Opt, WalkerTurningHasNoDisagreement) {
  const Problem p = MakeProblem({Vector3d(-0.5, 0, 0), Vector3d(0, 0, 0)},
                                {Vector3d(0, 3.0, 0), Vector3d(0, 0, 0)},
                                {Vector3d(0, 0, 0), Vector3d(0, 0, 1.2)});
  for (const char* backend : {"ipm", "ipopt"}) {
    for (int s : {0, 1}) {
      for (double w : {0.0, 0.001, 0.5, 0.999}) {
        OptMethod m(MakeParams(s, w, backend));
        Decomposition d;
        m.Decompose(p, &d);
        ExpectCertified(p, d, s, w);
        const Disagreement dis = ComputeDisagreement(p.r, d.h_I);
        EXPECT_NEAR(dis.F_I, 0.0, 1e-7) << backend << " s=" << s << " w=" << w;
        EXPECT_NEAR(dis.T_I, 0.0, 1e-7) << backend << " s=" << s << " w=" << w;
      }
    }
  }
}

// Proposition 2 [Donner2018 eq. 22–23]: for point masses (all r_i = 0) the optimal force
// parts are parallel to f_o and sum to it, so J* = (1−w)‖f_o‖ + w‖t_o‖ for any s, w.
TEST(Opt, PointMassMatchesClosedForm) {
  std::mt19937_64 rng(2018);  // seed 2018
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 2 + trial % 5;
    Problem p = testing::RandomProblem(rng, n);
    p.r.setZero();
    const Vector6d h_o = ObjectWrench(p.r, p.h);
    for (int s : {0, 1}) {
      for (double w : {0.001, 0.5, 0.999}) {
        OptMethod m(MakeParams(s, w));
        Decomposition d;
        m.Decompose(p, &d);
        ExpectCertified(p, d, s, w);
        const double closed = (1 - w) * h_o.head<3>().norm() + w * h_o.tail<3>().norm();
        const double cost = Cost(p.r, d.h_M, CostWeights{s, w});
        EXPECT_NEAR(cost, closed, 1e-8 * std::max(1.0, closed)) << "trial " << trial;
        // Eq. 22 with θ of eq. 23 is one optimal point; it must cost the same.
        double p_f = 0;
        for (int i = 0; i < n; ++i) p_f += std::max(p.h.col(i).head<3>().dot(h_o.head<3>()), 0.0);
        Wrenches pm = Wrenches::Zero(6, n);
        double p_t = 0;
        for (int i = 0; i < n; ++i) p_t += std::max(p.h.col(i).tail<3>().dot(h_o.tail<3>()), 0.0);
        for (int i = 0; i < n; ++i) {
          pm.col(i).head<3>() =
              std::max(p.h.col(i).head<3>().dot(h_o.head<3>()), 0.0) / p_f * h_o.head<3>();
          pm.col(i).tail<3>() =
              std::max(p.h.col(i).tail<3>().dot(h_o.tail<3>()), 0.0) / p_t * h_o.tail<3>();
        }
        EXPECT_NEAR(Cost(p.r, pm, CostWeights{s, w}), closed, 1e-9 * std::max(1.0, closed));
      }
    }
  }
}

using testing::RandomInstance;

// Cross-check of the two backends on seeded random instances (the issue's acceptance test).
// All 1000 instances are solved by the ipm and checked against its own KKT certificate
// (duality gap, which bounds J_ipm − J* from the dual side) and independently against (18)–(21)
// and the decomposition invariants. Every `kIpoptStride`-th instance is also solved by Ipopt
// (0.05–0.4 s per solve with ε = 1e-9 σ: 40–400 iterations): the stride 17 is coprime with the
// 54-instance period of (n, s, w), so the 59 cross-checked instances cover every combination.
// Under the sanitizers (which slow the instrumented code ~20×) 300 instances are solved and
// 18 cross-checked, which still covers every n, s and w.
// Tolerances:
//  * cost: 1e-6 relative. The ipm certifies J_ipm − J* ≤ gap ≤ 1e-10 J*; Ipopt's smoothed
//    optimum costs at most m ε ≤ 60 · 1e-9 σ more than J* when evaluated with exact norms
//    (m ≤ 6n norms, ε = 1e-9 σ) and can be at most ~1e-11 σ cheaper through infeasibility, so
//    the difference is ~6e-8 σ ≪ 1e-6 J* for J* ≳ 0.06 σ; the denominator max(J*, 0.1 σ)
//    keeps near-zero optima (pure squeeze, J* ≈ 0) from dividing by ~0.
//  * constraint violation: 1e-8 σ for both (Ipopt runs with constr_viol_tol 1e-11 in scaled
//    units and bound_relax_factor 0).
//  * ipm duality gap: 1e-8 relative (it stops at 1e-10).
// The instances are split into shards (separate ctest entries, so they run in parallel); each
// shard solves every instance k with k % kShards == shard by both backends, and at least 250
// per shard (1000 in all) must have an Ipopt reference that agrees: Ipopt itself hits its
// iteration limit on ~1% of them (no reference), hence 1040 instances. Under AddressSanitizer
// (Ipopt is ~10x slower there) 300 instances and every 17th one is cross-checked.
constexpr int kShards = 4;
class OptBackends : public ::testing::TestWithParam<int> {};

TEST_P(OptBackends, AgreeOnRandomInstances) {
  const int shard = GetParam();
  const std::uint64_t seed = 20180417;
  std::mt19937_64 rng(seed);
#if defined(__SANITIZE_ADDRESS__)
  const int instances = 300;
  const int kIpoptStride = 17;
  const int min_agreeing = 0;
#else
  const int instances = 1040;
  const int kIpoptStride = 1;
  const int min_agreeing = 250;
#endif
  int ipm_iterations = 0;
  int max_iterations = 0;
  int crossed = 0;
  int ipopt_failed = 0;
  double worst_rel = 0.0;
  for (int k = 0; k < instances; ++k) {
    const int n = 2 + k % 9;
    const int s = (k / 9) % 2;
    const double w = std::array<double, 3>{0.001, 0.5, 0.999}[(k / 18) % 3];
    const Problem p = RandomInstance(rng, n);
    if (k % kShards != shard) continue;
    const double sigma = Sigma(p);
    OptMethod ipm(MakeParams(s, w, "ipm"));
    Decomposition a;
    ipm.Decompose(p, &a);
    SCOPED_TRACE(::testing::Message()
                 << "seed " << seed << " instance " << k << " n=" << n << " s=" << s << " w=" << w);
    ASSERT_EQ(a.status, Status::kOk) << a.message;
    EXPECT_LE(a.duality_gap, 1e-8);
    EXPECT_LE(a.primal_residual, 1e-8);
    EXPECT_LE(a.dual_residual, 1e-8);
    EXPECT_LE(PlausibilityViolation(p.r, p.h, a.h_M), 1e-8 * sigma);
    EXPECT_TRUE(testing::SatisfiesDecompositionInvariants(p, a));
    ExpectRechecked(p, a, s, w);
    ipm_iterations += a.iterations;
    max_iterations = std::max(max_iterations, a.iterations);
    if (k % kIpoptStride != 0) continue;
    ++crossed;
    OptMethod ipopt(MakeParams(s, w, "ipopt"));
    Decomposition b;
    ipopt.Decompose(p, &b);
    if (b.status != Status::kOk) {
      // The smoothed NLP can hit Ipopt's iteration limit (ε = 1e-9 σ makes the norms nearly
      // kinked); such an instance has no reference, which is counted and bounded below.
      ++ipopt_failed;
      std::printf("instance %d: no ipopt reference (%s)\n", k, b.message.c_str());
      continue;
    }
    EXPECT_LE(PlausibilityViolation(p.r, p.h, b.h_M), 1e-8 * sigma);
    EXPECT_TRUE(testing::SatisfiesDecompositionInvariants(p, b));
    ExpectRechecked(p, b, s, w);
    const double ja = Cost(p.r, a.h_M, CostWeights{s, w});
    const double jb = Cost(p.r, b.h_M, CostWeights{s, w});
    const double rel = std::abs(ja - jb) / std::max(ja, 0.1 * sigma);
    worst_rel = std::max(worst_rel, rel);
    EXPECT_LE(rel, 1e-6) << "ipm " << ja << " ipopt " << jb;
  }
  const int solved = (instances - shard + kShards - 1) / kShards;
  std::printf(
      "seed %llu shard %d/%d: %d instances (%d cross-checked with ipopt), ipm mean iterations "
      "%.2f, max %d, worst cost diff %.3g\n",
      static_cast<unsigned long long>(seed), shard, kShards, solved, crossed,
      static_cast<double>(ipm_iterations) / solved, max_iterations, worst_rel);
  EXPECT_LE(ipopt_failed, crossed / 20) << "ipopt failed on " << ipopt_failed << " of " << crossed;
  EXPECT_GE(crossed - ipopt_failed, min_agreeing);
}

INSTANTIATE_TEST_SUITE_P(Shards, OptBackends, ::testing::Range(0, kShards));

// The ipm on its own, with the Ipopt fallback switched off: the tests above accept a fallback
// answer, so a change that makes the ipm fail on some instances would pass them unnoticed
// (only slower). Two seeded families are solved cold and then warm along a 0.1 % drift:
//  * the planar two-effector problems of beam2d_benchmark (PlanarTwoEffectorProblems, seed
//    20181017) at s = 0, w = 0.999999, the badly scaled near-pTtTC cost on which an earlier
//    rewrite of the Newton assembly lost the cone interior on one instance;
//  * 540 instances of the issue's distribution (RandomInstance: exact zeros, 0.01–100 N) for
//    every n = 2…10, s ∈ {0, 1} and w ∈ {0.001, 0.5, 0.999, 0.999999}.
// Each answer must carry the ipm's own certificate (gap, residuals ≤ 1e-8) and satisfy
// (18)–(21) to 1e-8 σ. Most runs must meet the gap tolerance itself (1e-13) rather than stop
// at the round-off floor and fall back to their best iterate: the median gap of the iterated
// solves is at most 1e-13 and the 90th percentile at most 1e-12. (Refining the z rows of the
// KKT system too, which injects the rounding of W² W⁻² into the directions, gave a median of
// 6.1e-13 and a 90th percentile of 5.9e-12 on these families.)
TEST(Opt, IpmAloneSolvesSeededFamilies) {
  struct Case {
    Problem p;
    int s;
    double w;
  };
  std::vector<Case> cases;
  for (const Problem& p : testing::PlanarTwoEffectorProblems(20181017, 256)) {
    cases.push_back({p, 0, 0.999999});
  }
  std::mt19937_64 rng(20261217);
  for (int k = 0; k < 540; ++k) {
    const int n = 2 + k % 9;
    const int s = (k / 9) % 2;
    const double w = std::array<double, 4>{0.001, 0.5, 0.999, 0.999999}[(k / 18) % 4];
    cases.push_back({RandomInstance(rng, n), s, w});
  }
  int iterations = 0;
  std::vector<double> gaps;  // reported duality gaps of the solves that iterated
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    OptMethod::Params params = MakeParams(c.s, c.w, "ipm");
    params.fallback = "none";
    OptMethod m(params);
    m.SetWarmStart(true);
    Decomposition d;
    for (int step = 0; step < 2; ++step) {
      Problem p = c.p;
      p.h *= 1.0 + 1e-3 * step;
      m.Decompose(p, &d);
      SCOPED_TRACE(::testing::Message() << "case " << k << " n=" << p.n() << " s=" << c.s
                                        << " w=" << c.w << " step " << step);
      ASSERT_EQ(d.status, Status::kOk) << d.message;
      EXPECT_LE(d.duality_gap, 1e-8);
      EXPECT_LE(d.primal_residual, 1e-8);
      EXPECT_LE(d.dual_residual, 1e-8);
      EXPECT_LE(PlausibilityViolation(p.r, p.h, d.h_M), 1e-8 * std::max(Sigma(p), 1e-300));
      EXPECT_TRUE(testing::SatisfiesDecompositionInvariants(p, d));
      EXPECT_STREQ(d.backend, "ipm");
      EXPECT_FALSE(d.fallback);
      ExpectRechecked(p, d, c.s, c.w);
      iterations += d.iterations;
      if (d.iterations > 0) gaps.push_back(d.duality_gap);
    }
  }
  std::sort(gaps.begin(), gaps.end());
  ASSERT_GT(gaps.size(), cases.size());
  const double median = gaps[gaps.size() / 2];
  const double p90 = gaps[gaps.size() * 9 / 10];
  EXPECT_LE(median, 1e-13);
  EXPECT_LE(p90, 1e-12);
  std::printf("%zu cases, cold then warm: %d ipm iterations, gap median %.2g, p90 %.2g\n",
              cases.size(), iterations, median, p90);
}

// The Ipopt fallback names itself: with the ipm held to one iteration (too few for any
// non-trivial problem) every answer comes from Ipopt, is marked as a fallback and carries no
// duality gap (NaN, not 0: Ipopt certifies none). Its optimality is shown by the independent
// re-check instead. With fallback = none the same samples fail, naming the ipm.
TEST(Opt, FallbackAnswersNameTheirBackend) {
  OptMethod::Params params = MakeParams(0, 0.5, "ipm");
  params.max_iterations = 1;
  OptMethod with_fallback(params);
  params.fallback = "none";
  OptMethod without(params);
  OptMethod plain(MakeParams(0, 0.5, "ipm"));
  for (const auto& np : testing::ConformanceProblems(2018)) {
    if (np.name.rfind("random_", 0) != 0) continue;
    SCOPED_TRACE(np.name);
    const Problem& p = np.problem;
    Decomposition d;
    with_fallback.Decompose(p, &d);
    ExpectCertified(p, d, 0, 0.5);
    EXPECT_STREQ(d.backend, "ipopt");
    EXPECT_TRUE(d.fallback);
    EXPECT_TRUE(std::isnan(d.duality_gap));
    Decomposition e;
    EXPECT_EQ(without.Decompose(p, &e), Status::kFailed);
    EXPECT_STREQ(e.backend, "ipm");
    EXPECT_FALSE(e.fallback);
    Decomposition f;
    plain.Decompose(p, &f);
    EXPECT_STREQ(f.backend, "ipm");
    EXPECT_FALSE(f.fallback);
    EXPECT_TRUE(std::isfinite(f.duality_gap));
  }
}

TEST(Opt, HostileInputsYieldStatus) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Problem> problems;
  problems.push_back(MakeProblem({Vector3d(-0.5, 0, 0), Vector3d(0.5, 0, 0)},
                                 {Vector3d::Zero(), Vector3d::Zero()}, {}));  // all zero
  problems.push_back(MakeProblem({Vector3d::Zero(), Vector3d::Zero(), Vector3d::Zero()},
                                 {Vector3d(1, 2, 3), Vector3d(-1, 0, 2), Vector3d(0, 0, -4)},
                                 {Vector3d(0.1, 0, 0), Vector3d(0, 0, 0), Vector3d(0, 1, 0)}));
  problems.push_back(MakeProblem({Vector3d(0.1, 0.2, 0.3)}, {Vector3d(1, 2, 3)},
                                 {Vector3d(0.1, -0.2, 0.3)}));  // n = 1
  problems.push_back(MakeProblem({Vector3d(-1, 0, 0), Vector3d(0, 0, 0), Vector3d(1, 0, 0)},
                                 {Vector3d(1, 0, 0), Vector3d(-2, 0, 0), Vector3d(3, 0, 0)},
                                 {}));  // collinear, forces along the line
  problems.push_back(MakeProblem({Vector3d(-1, 0, 0), Vector3d(0, 0, 0), Vector3d(1, 0, 0)},
                                 {Vector3d(1, 1, 0), Vector3d(-2, 0, 1), Vector3d(3, -1, 0)},
                                 {Vector3d(0, 0, 1), Vector3d(0, 0, 0), Vector3d(0, 0, -1)}));
  for (double mag : {1e-9, 1e6}) {
    problems.push_back(MakeProblem({Vector3d(-0.5, 0.1, 0), Vector3d(0.5, 0, 0.2)},
                                   {Vector3d(mag, 2 * mag, 0), Vector3d(-mag, 0, mag)},
                                   {Vector3d(0, 0, 0.1 * mag), Vector3d(0.2 * mag, 0, 0)}));
  }
  // Mixed magnitudes: a 1e-9 N effector next to 1e6 N ones.
  problems.push_back(MakeProblem({Vector3d(-0.5, 0, 0), Vector3d(0.5, 0, 0), Vector3d(0, 0.3, 0)},
                                 {Vector3d(1e6, 0, 0), Vector3d(-1e6, 1, 0), Vector3d(1e-9, 0, 0)},
                                 {}));
  for (const char* backend : {"ipm", "ipopt"}) {
    for (const Problem& p : problems) {
      OptMethod m(MakeParams(1, 0.5, backend));
      Decomposition d;
      m.Decompose(p, &d);
      ExpectCertified(p, d, 1, 0.5);
    }
    Problem bad = problems[1];
    bad.h(2, 1) = nan;
    OptMethod m(MakeParams(0, 0.5, backend));
    Decomposition d;
    EXPECT_EQ(m.Decompose(bad, &d), Status::kFailed);
  }
}

TEST(Opt, AllZeroAndSingleEffectorAreExact) {
  OptMethod m(MakeParams(0, 0.5));
  const Problem one =
      MakeProblem({Vector3d(0.1, 0.2, 0.3)}, {Vector3d(1, 2, 3)}, {Vector3d(0.1, -0.2, 0.3)});
  Decomposition d;
  m.Decompose(one, &d);
  ExpectCertified(one, d, 0, 0.5);
  EXPECT_LE(d.h_I.cwiseAbs().maxCoeff(), 1e-14);
}

TEST(Opt, RejectsInvalidParameters) {
  EXPECT_THROW(OptMethod(MakeParams(0, 1.0)), InputError);
  EXPECT_THROW(OptMethod(MakeParams(0, -0.1)), InputError);
  EXPECT_THROW(OptMethod(MakeParams(0, 0.5, "cvx")), InputError);
  EXPECT_NO_THROW(OptMethod(MakeParams(1, 0.0)));
  // Both backends are selectable through the parameter binding that the CLI and TOML use.
  for (const char* backend : {"ipm", "ipopt"}) {
    OptMethod::Params params;
    IssueCollector issues;
    ParamValues values;
    values["backend"] = ParseCommandLineValue(backend);
    ApplyParamValues(values, "", &issues, [&params](ParamVisitor& v) { params.Visit(v); });
    EXPECT_TRUE(issues.empty()) << backend;
    EXPECT_EQ(params.backend, backend);
  }
}

// w = 0: the torque terms vanish (dual degenerate); the answer is still certified and costs
// the same in both backends.
TEST(Opt, ZeroWeightIsCertified) {
  std::mt19937_64 rng(99);  // seed 99
  for (int k = 0; k < 50; ++k) {
    const Problem p = RandomInstance(rng, 2 + k % 6);
    OptMethod a(MakeParams(k % 2, 0.0, "ipm"));
    OptMethod b(MakeParams(k % 2, 0.0, "ipopt"));
    Decomposition da, db;
    a.Decompose(p, &da);
    b.Decompose(p, &db);
    ExpectCertified(p, da, k % 2, 0.0);
    ExpectCertified(p, db, k % 2, 0.0);
    EXPECT_LE(da.duality_gap, 1e-8);
    const double ja = Cost(p.r, da.h_M, CostWeights{k % 2, 0.0});
    const double jb = Cost(p.r, db.h_M, CostWeights{k % 2, 0.0});
    EXPECT_LE(std::abs(ja - jb), 1e-6 * std::max(ja, 0.1 * Sigma(p))) << k;
  }
}

TEST(Opt, DecomposeDoesNotAllocateAfterPrepare) {
  std::mt19937_64 rng(5);  // seed 5
  for (int n : {2, 3, 10, 32}) {
    OptMethod m(MakeParams(1, 0.5));
    m.SetWarmStart(true);
    Decomposition d;
    d.Resize(n);
    Problem p = RandomInstance(rng, n);
    m.Decompose(p, &d);  // prepares
    for (int k = 0; k < 5; ++k) {
      p.h += 0.01 * testing::RandomProblem(rng, n).h;
      std::size_t count = 0;
      {
        Eigen::internal::set_is_malloc_allowed(false);
        testing::AllocationScope scope;
        m.Decompose(p, &d);
        count = scope.count();
        Eigen::internal::set_is_malloc_allowed(true);
      }
      EXPECT_EQ(count, 0u) << "n=" << n;
      EXPECT_EQ(d.status, Status::kOk) << d.message;
    }
  }
}

// A smooth series: warm starts give the same certified answers with fewer iterations (on this
// series 9.3–10.8 mean iterations warm against 15.6–17.4 cold).
TEST(Opt, WarmStartAlongSeries) {
  std::mt19937_64 rng(11);  // seed 11
  for (int n : {2, 4, 10}) {
    const Problem base = testing::RandomProblem(rng, n);
    const Problem drift = testing::RandomProblem(rng, n);
    OptMethod cold(MakeParams(0, 0.5));
    OptMethod warm(MakeParams(0, 0.5));
    warm.SetWarmStart(true);
    int cold_it = 0, warm_it = 0;
    for (int k = 0; k < 200; ++k) {
      Problem p = base;
      p.h += std::sin(2 * M_PI * 0.5 * k * 1e-3) * drift.h;  // 0.5 Hz at 1 kHz
      Decomposition a, b;
      cold.Decompose(p, &a);
      warm.Decompose(p, &b);
      ExpectCertified(p, a, 0, 0.5);
      ExpectCertified(p, b, 0, 0.5);
      const double ja = Cost(p.r, a.h_M, CostWeights{0, 0.5});
      const double jb = Cost(p.r, b.h_M, CostWeights{0, 0.5});
      EXPECT_NEAR(ja, jb, 1e-8 * std::max(1.0, ja));
      cold_it += a.iterations;
      warm_it += b.iterations;
      // Every sample after the first starts from the previous solution (the runner's
      // iterations_warm_* count it as warm); the cold method's never do.
      EXPECT_FALSE(a.warm_started) << "n=" << n << " k=" << k;
      EXPECT_EQ(b.warm_started, k > 0) << "n=" << n << " k=" << k;
    }
    std::printf("n=%d: mean iterations cold %.2f warm %.2f\n", n, cold_it / 200.0, warm_it / 200.0);
    // The purpose of warm starts: fewer iterations along a smooth series than cold starts.
    EXPECT_LT(warm_it, cold_it) << "n=" << n;
  }
}

}  // namespace
}  // namespace wb
