/// \file
/// `schmidts` against `opt` on point-mass n = 3 instances in the spirit of Donner2018 Fig. 5.

#include "methods/schmidts/schmidts.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "framework/catalog.hpp"
#include "framework/core/grasp.hpp"
#include "framework/core/measures.hpp"
#include "methods/optimization/opt_method.hpp"
#include "tests/support/canonical_problems.hpp"
#include "tests/support/invariants.hpp"

namespace wb {
namespace {

double SumForceNorms(const Wrenches& h) { return h.topRows<3>().colwise().norm().sum(); }

/// opt with default parameters (s = 0, w = 0.5); Ipopt backend when the default one fails.
Decomposition RunOpt(const Problem& p) {
  Decomposition d;
  auto opt = CreateMethod(BuiltinMethods(), "opt", {});
  if (opt->Decompose(p, &d) == Status::kOk) return d;
  OptMethod::Params params;
  params.backend = "ipopt";
  OptMethod ipopt(params);
  ipopt.Decompose(p, &d);
  return d;
}

Decomposition RunSchmidts(const Problem& p, int starts = 8) {
  SchmidtsMethod::Params params;
  params.starts = starts;
  SchmidtsMethod method{params};
  Decomposition d;
  method.Decompose(p, &d);
  return d;
}

// Point mass (r_i = 0, Donner2018 footnote 3) with f_o = (4, 2, 0) N as in Sec. III-A's example
// and one effector opposing f_o, as in Fig. 5. opt gives manipulation forces parallel to f_o, so
// Σ‖f_M,i‖ = ‖f_o‖ = √20 = 4.47 N (the paper's 4.47 N); maximising h_Iᵀh_I pushes the f_M,i to
// the circles of (19), not parallel to f_o, so both sums grow (paper: 9.69 vs 7.85 N internal,
// 5.58 vs 4.47 N manipulation). The forces of Fig. 5 are not given in the text; these are ours.
TEST(Schmidts, LargerInternalAndManipulationForcesThanOpt) {
  const std::vector<std::vector<Vector3d>> instances = {
      {Vector3d(3, 2, 0), Vector3d(2.5, -1, 0), Vector3d(-1.5, 1, 0)},
      {Vector3d(4, 3, 0), Vector3d(1, -2, 0), Vector3d(-1, 1, 0)},
      {Vector3d(2, 3, 0), Vector3d(4, 0, 0), Vector3d(-2, -1, 0)},
  };
  for (const auto& f : instances) {
    const Problem p =
        testing::MakeProblem({Vector3d::Zero(), Vector3d::Zero(), Vector3d::Zero()}, f, {});
    const Decomposition d_opt = RunOpt(p);
    const Decomposition d_s = RunSchmidts(p);
    ASSERT_EQ(d_opt.status, Status::kOk) << d_opt.message;
    ASSERT_EQ(d_s.status, Status::kOk) << d_s.message;
    EXPECT_TRUE(testing::SatisfiesDecompositionInvariants(p, d_s, 1e-8));
    EXPECT_LT(PlausibilityViolation(p.r, p.h, d_s.h_M), 1e-7);
    const double fi_opt = SumForceNorms(d_opt.h_I), fm_opt = SumForceNorms(d_opt.h_M);
    const double fi_s = SumForceNorms(d_s.h_I), fm_s = SumForceNorms(d_s.h_M);
    std::printf(
        "f = (%g,%g) (%g,%g) (%g,%g): opt sum|f_I| %.3f sum|f_M| %.3f; schmidts %.3f %.3f "
        "(status %s, %d Ipopt iterations)\n",
        f[0].x(), f[0].y(), f[1].x(), f[1].y(), f[2].x(), f[2].y(), fi_opt, fm_opt, fi_s, fm_s,
        StatusName(d_s.status), d_s.iterations);
    // opt's Σ‖f_M‖ is ‖f_o‖ (Donner2018 Prop. 2); solver tolerance 1e-6 N.
    EXPECT_NEAR(fm_opt, ObjectWrench(p.r, p.h).head<3>().norm(), 1e-6);
    // Donner2018 Sec. III-A: both sums larger for the maximisation; margin 1e-3 N ≫ tolerances.
    EXPECT_GT(fi_s, fi_opt + 1e-3);
    EXPECT_GT(fm_s, fm_opt + 1e-3);
    // The maximisation is at least as large in its own objective f_Iᵀf_I as opt's point.
    EXPECT_GE(d_s.h_I.topRows<3>().squaredNorm(), d_opt.h_I.topRows<3>().squaredNorm() - 1e-9);
  }
}

// The objective is the internal force f_Iᵀ f_I [Donner2018 Fig. 5(c)], not h_Iᵀ h_I: with
// applied torques the two disagree. Effectors at r = (∓1, 0, 0) apply the couple f = (0, ∓a, 0)
// and the torques t = (0, 0, ±b), so f_o = 0 and t_o = (0, 0, 2a). With f_M,2 = −f_M,1 = (x, y, z)
// and τ_i the z torque of t_M,i, (18) reads 2y + τ_1 + τ_2 = 2a, (21) gives τ_1 ∈ [0, b],
// τ_2 ∈ [−b, 0], (19) gives x² + y² + z² ≤ a y, and f_Iᵀ f_I = 2 (x² + z² + (a − y)²) ≤
// 2a (a − y), with equality on the sphere. Hence max f_Iᵀ f_I = a b at y = a − b/2, τ_1 = b,
// τ_2 = 0 (for b ≤ 2a). Maximising h_Iᵀ h_I instead also rewards t_I = t − t_M: for b > a it
// keeps the torques internal and makes the forces manipulation (y → a, f_I → 0).
TEST(Schmidts, MaximisesInternalForcesNotTheWrenchNorm) {
  const double a = 1.0, b = 1.5;
  const Problem p = testing::MakeProblem({Vector3d(-1, 0, 0), Vector3d(1, 0, 0)},
                                         {Vector3d(0, -a, 0), Vector3d(0, a, 0)},
                                         {Vector3d(0, 0, b), Vector3d(0, 0, -b)});
  const Decomposition d = RunSchmidts(p);
  ASSERT_EQ(d.status, Status::kOk) << d.message;
  EXPECT_TRUE(testing::SatisfiesDecompositionInvariants(p, d, 1e-8));
  EXPECT_LT(PlausibilityViolation(p.r, p.h, d.h_M), 2e-7);
  const double fi2 = d.h_I.topRows<3>().squaredNorm();
  std::printf("f_I^T f_I = %.9f (maximum a b = %g), t_M,z = %.6f %.6f\n", fi2, a * b, d.h_M(5, 0),
              d.h_M(5, 1));
  // A feasible point within δ = 2e-7 of the balls changes 2a(a − y) by O(a δ): 1e-5 is loose
  // for that and far below the gap to the h_Iᵀh_I answer (f_Iᵀf_I ≈ 0).
  EXPECT_NEAR(fi2, a * b, 1e-5);
  EXPECT_NEAR(d.h_M(1, 1), a - b / 2, 1e-5);  // y
  EXPECT_NEAR(d.h_M(5, 0), b, 1e-5);          // τ_1
  EXPECT_NEAR(d.h_M(5, 1), 0.0, 1e-5);        // τ_2
}

TEST(Schmidts, GeneralProblemsAreFeasibleDecompositions) {
  for (const auto& np : testing::ConformanceProblems(2016)) {
    SCOPED_TRACE(np.name);
    const Decomposition d = RunSchmidts(np.problem, 2);  // 2 starts: feasibility only
    if (d.status != Status::kOk) {
      EXPECT_FALSE(d.message.empty());
      continue;
    }
    EXPECT_TRUE(testing::SatisfiesDecompositionInvariants(np.problem, d, 1e-7));
  }
}

// The problem is solved at unit magnitude (h / max|h|), so nanonewtons and meganewtons give the
// unit answer scaled: same starts, same Ipopt path up to the rounding of the scaled input (the
// local maximum found is the same; 1e-6 is far above that rounding and far below any other
// local maximum's distance).
TEST(Schmidts, TinyAndLargeWrenchesGiveTheScaledAnswer) {
  const Problem unit = testing::MakeProblem({Vector3d(-0.5, 0, 0), Vector3d(0.5, 0, 0)},
                                            {Vector3d(3, 1, 0), Vector3d(-1, 2, 0.5)},
                                            {Vector3d(0, 0, 0.1), Vector3d(0.2, 0, 0)});
  const Decomposition d_unit = RunSchmidts(unit, 2);
  ASSERT_EQ(d_unit.status, Status::kOk) << d_unit.message;
  for (double lambda : {1e-9, 1e6}) {
    SCOPED_TRACE("h * " + std::to_string(lambda));
    Problem p = unit;
    p.h *= lambda;
    const Decomposition d = RunSchmidts(p, 2);
    ASSERT_EQ(d.status, Status::kOk) << d.message;
    EXPECT_LT((d.h_M / lambda - d_unit.h_M).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LE(PlausibilityViolation(p.r, p.h, d.h_M), 1e-7 * p.h.cwiseAbs().maxCoeff());
  }
}

}  // namespace
}  // namespace wb
