/// \file
/// The conformance suite: every available method of the catalogue on the canonical problems
/// (ARCHITECTURE.md "Tests"). Checks G h_M = G h, G h_I = 0, h_M + h_I = h, determinism,
/// effector permutation, rotation of {o} (where the method claims it), and no heap use in
/// Decompose (where claimed). A method that does not apply must say so with a message; on the
/// problems MustSolve names for it (tests/support/required_outcomes.hpp) it must return ok, and
/// every ok answer of `opt` must pass the independent re-check of opt_certificate.hpp.

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "framework/catalog.hpp"
#include "tests/support/allocation_counter.hpp"
#include "tests/support/canonical_problems.hpp"
#include "tests/support/invariants.hpp"
#include "tests/support/opt_certificate.hpp"
#include "tests/support/required_outcomes.hpp"

namespace wb {
namespace {

constexpr std::uint64_t kSeed = 2018;

std::vector<std::string> AvailableMethodIds() {
  std::vector<std::string> ids;
  for (const auto& entry : BuiltinMethods()) {
    // A method that needs parameters (external: a command) is tested by its own suite.
    if (entry.available && !entry.needs_params) ids.push_back(entry.info.id);
  }
  return ids;
}

class ConformanceTest : public ::testing::TestWithParam<std::string> {
 protected:
  std::unique_ptr<Method> Make() const { return CreateMethod(BuiltinMethods(), GetParam(), {}); }

  /// The canonical problems for this method: all of them, except that methods too slow for time
  /// series (multi-start non-convex solves taking seconds) get the paper examples only, so the
  /// suite stays within CI's time under sanitizers; their own tests cover random grasps.
  std::vector<testing::NamedProblem> Problems() const {
    auto all = testing::ConformanceProblems(kSeed);
    if (FindMethod(BuiltinMethods(), GetParam())->info.capabilities.time_series) return all;
    std::vector<testing::NamedProblem> few;
    for (auto& np : all) {
      if (np.name.rfind("random_", 0) != 0) few.push_back(std::move(np));
    }
    return few;
  }
};

TEST_P(ConformanceTest, InvariantsHoldOrStatusExplains) {
  auto method = Make();
  int ok = 0;
  for (const auto& [name, p] : Problems()) {
    Decomposition d;
    const Status status = method->Decompose(p, &d);
    if (status == Status::kOk) {
      ++ok;
      EXPECT_TRUE(testing::SatisfiesDecompositionInvariants(p, d)) << GetParam() << " on " << name;
    } else {
      EXPECT_FALSE(d.message.empty()) << GetParam() << " on " << name << ": status without reason";
    }
  }
  // Every method applies to at least one canonical problem (the set spans 1-D, planar, 3-D,
  // with and without dynamics).
  EXPECT_GT(ok, 0) << GetParam();
}

TEST_P(ConformanceTest, SolvesTheProblemsOfItsDomain) {
  auto method = Make();
  EXPECT_TRUE(testing::SolvesEveryRequiredProblem(*method, Problems()));
}

// opt's answers are checked by numbers the solver did not compute: (18)–(21) and a Lagrangian
// lower bound on J* (default weights s = 0, w = 0.5).
TEST_P(ConformanceTest, OptAnswersPassTheIndependentRecheck) {
  if (GetParam() != "opt") GTEST_SKIP() << "the re-check is of Donner2018 eq. 17-21 answers";
  auto method = Make();
  int checked = 0;
  for (const auto& [name, p] : Problems()) {
    Decomposition d;
    if (method->Decompose(p, &d) != Status::kOk) continue;
    ++checked;
    EXPECT_TRUE(testing::PassesOptRecheck(p, d, 0, 0.5)) << name;
  }
  EXPECT_GT(checked, 0);
}

/// A method that claims to be `opt` and answers `failed` to everything.
class AlwaysFails final : public Method {
 public:
  AlwaysFails() : Method(FindMethod(BuiltinMethods(), "opt")->info) {}

 protected:
  void DoDecompose(const Problem&, Decomposition* out) override {
    out->Fail(Status::kFailed, "broken on purpose");
  }
};

/// A method that claims to be `opt` and returns the pseudoinverse split h_M = G†G h: feasible
/// for (18) but neither inside (19)–(21) in general nor of minimum cost.
class ReturnsPseudoinverse final : public Method {
 public:
  ReturnsPseudoinverse() : Method(FindMethod(BuiltinMethods(), "opt")->info) {}

 protected:
  void DoDecompose(const Problem& p, Decomposition* out) override {
    auto pinv = CreateMethod(BuiltinMethods(), "pinv", {});
    Decomposition d;
    pinv->Decompose(p, &d);
    out->h_M = d.h_M;
    out->h_I = d.h_I;
  }
};

// The checks above can fail: a method answering `failed` on its domain does not pass the
// required-problem check, and plausible-looking wrong answers do not pass the re-check.
TEST(ConformanceChecks, RejectBrokenMethods) {
  AlwaysFails broken;
  const auto problems = testing::ConformanceProblems(kSeed);
  EXPECT_FALSE(testing::SolvesEveryRequiredProblem(broken, problems));
  ReturnsPseudoinverse wrong;
  int rejected = 0;
  for (const auto& [name, p] : problems) {
    Decomposition d;
    if (wrong.Decompose(p, &d) != Status::kOk) continue;
    rejected += !testing::PassesOptRecheck(p, d, 0, 0.5);
  }
  // Every problem with disagreement: G†G h is not opt's answer there.
  EXPECT_GE(rejected, 10);
  // h_M = h is feasible but costs more than opt's minimum wherever some force opposes f_o.
  const Problem fig2 = testing::DonnerFig2(3, -1);
  Decomposition all;
  all.Resize(2);
  all.h_M = fig2.h;
  all.h_I.setZero();
  EXPECT_FALSE(testing::PassesOptRecheck(fig2, all, 0, 0.5));
}

TEST_P(ConformanceTest, Deterministic) {
  auto a = Make();
  auto b = Make();
  for (const auto& [name, p] : Problems()) {
    Decomposition da, db, da2;
    a->Decompose(p, &da);
    b->Decompose(p, &db);
    a->Decompose(p, &da2);
    EXPECT_EQ(da.status, db.status) << name;
    if (da.status != Status::kOk) continue;
    EXPECT_TRUE(da.h_M == db.h_M) << GetParam() << " on " << name << ": two instances differ";
    EXPECT_TRUE(da.h_M == da2.h_M) << GetParam() << " on " << name << ": repeated call differs";
  }
}

TEST_P(ConformanceTest, EffectorPermutation) {
  auto method = Make();
  if (!method->info().capabilities.permutation_invariant) {
    GTEST_SKIP() << GetParam() << ": " << method->info().invariance_note;
  }
  std::mt19937_64 rng(kSeed);
  for (const auto& [name, p] : Problems()) {
    std::vector<int> perm(static_cast<size_t>(p.n()));
    for (size_t k = 0; k < perm.size(); ++k) perm[k] = static_cast<int>(perm.size() - 1 - k);
    const Problem q = testing::Permuted(p, perm);
    Decomposition dp, dq;
    method->Decompose(p, &dp);
    method->Decompose(q, &dq);
    ASSERT_EQ(dp.status, dq.status) << name;
    if (dp.status != Status::kOk) continue;
    Wrenches expected(6, p.n());
    for (size_t k = 0; k < perm.size(); ++k)
      expected.col(static_cast<Eigen::Index>(k)) = dp.h_M.col(perm[k]);
    // Sums are accumulated in another order: a few ulps of the wrench scale. An iterative
    // method stops at its certified tolerance instead (opt: duality gap ≤ 1e-8 relative
    // accepted); at a non-strictly complementary optimum the iterate is O(√gap) from it, so
    // 1e-6 as in the rotation test.
    const double perm_tol = method->info().capabilities.iterative ? 1e-6 : 1e-9;
    EXPECT_LT(testing::RelativeDifference(dq.h_M, expected, testing::WrenchScale(p)), perm_tol)
        << GetParam() << " on " << name;
  }
}

TEST_P(ConformanceTest, RotationOfObjectFrame) {
  auto method = Make();
  if (!method->info().capabilities.rotation_invariant) {
    GTEST_SKIP() << GetParam() << ": " << method->info().invariance_note;
  }
  std::mt19937_64 rng(kSeed + 1);
  for (const auto& [name, p] : Problems()) {
    const Matrix3d R = testing::RandomRotation(rng);
    const Problem q = testing::Rotated(p, R);
    Decomposition dp, dq;
    method->Decompose(p, &dp);
    method->Decompose(q, &dq);
    if (dp.status != Status::kOk || dq.status != Status::kOk) {
      // Methods restricted to special geometry (e.g. planar) may only apply in one frame.
      continue;
    }
    Wrenches expected(6, p.n());
    expected.topRows<3>() = R * dp.h_M.topRows<3>();
    expected.bottomRows<3>() = R * dp.h_M.bottomRows<3>();
    // Iterative methods are compared to their own tolerance; closed-form ones to round-off.
    const double tol = method->info().capabilities.iterative ? 1e-6 : 1e-9;
    EXPECT_LT(testing::RelativeDifference(dq.h_M, expected, testing::WrenchScale(p)), tol)
        << GetParam() << " on " << name;
  }
}

/// Heap allocations (malloc and operator new, see allocation_counter.hpp) of one Decompose of
/// `p` after Prepare and a first Decompose into the same output; -1 when that one is not ok
/// (failure paths may allocate a message). With `eigen_check`, Eigen's own debug check is armed
/// as well (it aborts on an allocation in builds without NDEBUG).
long long DecomposeAllocations(Method& method, const Problem& p, bool eigen_check) {
  Decomposition d;
  d.Resize(p.n());
  method.Prepare(p.n());
  if (method.Decompose(p, &d) != Status::kOk) return -1;
  if (eigen_check) Eigen::internal::set_is_malloc_allowed(false);
  testing::AllocationScope scope;
  method.Decompose(p, &d);
  const std::size_t allocations = scope.count();
  if (eigen_check) Eigen::internal::set_is_malloc_allowed(true);
  return static_cast<long long>(allocations);
}

TEST_P(ConformanceTest, NoHeapUseInDecompose) {
  auto method = Make();
  if (!method->info().capabilities.allocation_free) {
    GTEST_SKIP() << GetParam() << " does not claim to be allocation-free";
  }
  for (const auto& [name, p] : Problems()) {
    const long long allocations = DecomposeAllocations(*method, p, true);
    if (allocations < 0) continue;
    EXPECT_EQ(allocations, 0) << GetParam() << " on " << name;
  }
}

/// h_M = h through an Eigen temporary that is freed and re-acquired on every call (std::malloc
/// inside Eigen, no operator new): what the check above must catch in every build type.
class EigenAllocatingMethod final : public Method {
 public:
  EigenAllocatingMethod() : Method(MethodInfo{}) {}

 protected:
  void DoDecompose(const Problem& p, Decomposition* out) override {
    scratch_.resize(0, 0);
    scratch_ = p.h;
    out->h_M = scratch_;
  }

 private:
  Eigen::MatrixXd scratch_;
};

/// A method that allocates only once, in a std::vector (operator new).
class VectorAllocatingMethod final : public Method {
 public:
  VectorAllocatingMethod() : Method(MethodInfo{}) {}

 protected:
  void DoDecompose(const Problem& p, Decomposition* out) override {
    scratch_ = std::vector<double>(p.h.data(), p.h.data() + p.h.size());
    out->h_M = Eigen::Map<const Wrenches>(scratch_.data(), 6, p.n());
  }

 private:
  std::vector<double> scratch_;
};

// The no-heap-use check sees Eigen's heap use (std::malloc) and operator new in Release builds,
// where Eigen::internal::set_is_malloc_allowed is compiled out.
TEST(NoHeapUseCheck, SeesEigenAndOperatorNewAllocations) {
  const Problem p = testing::DonnerFig2(2, 0);
  EigenAllocatingMethod eigen_allocating;
  EXPECT_GE(DecomposeAllocations(eigen_allocating, p, false), 1);
  VectorAllocatingMethod vector_allocating;
  EXPECT_GE(DecomposeAllocations(vector_allocating, p, false), 1);
  // And a method that does not allocate counts zero (the counter is not always positive).
  std::unique_ptr<Method> pinv = CreateMethod(BuiltinMethods(), "pinv", {});
  EXPECT_EQ(DecomposeAllocations(*pinv, p, false), 0);
}

TEST_P(ConformanceTest, RejectsNonFiniteInput) {
  auto method = Make();
  Problem p = testing::DonnerFig2(2, 0);
  p.h(0, 1) = std::numeric_limits<double>::quiet_NaN();
  Decomposition d;
  EXPECT_NE(method->Decompose(p, &d), Status::kOk);
  EXPECT_FALSE(d.message.empty());
}

INSTANTIATE_TEST_SUITE_P(AllMethods, ConformanceTest, ::testing::ValuesIn(AvailableMethodIds()),
                         [](const auto& test_info) { return test_info.param; });

}  // namespace
}  // namespace wb
