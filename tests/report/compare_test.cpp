/// \file
/// `bench compare`: the Mann–Whitney U test against hand-computed examples, and comparisons of
/// two code versions of the same cells (one database) and of two databases, written by the
/// runner with fake scenes and methods, including a slowed-down contender flagged as a
/// regression.

#include "framework/report/compare.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>

#include "framework/core/error.hpp"
#include "framework/experiment/experiment.hpp"
#include "framework/runner/runner.hpp"
#include "tests/report/report_test_support.hpp"
#include "tests/runner/fake_plugins.hpp"

namespace wb {
namespace {

TEST(MannWhitneyU, TiedExampleMatchesTheHandComputation) {
  // Pooled and sorted: 1 2 3 3 4 5 6 7 8, ranks 1 2 3.5 3.5 5 6 7 8 9 (the two 3s share 3.5).
  // R_a = 1 + 2 + 3.5 + 5 = 11.5, U_a = 11.5 − 4·5/2 = 1.5, E[U] = 4·5/2 = 10.
  // One tie group of t = 2: Σ(t³ − t) = 6; σ² = 20/12 · (10 − 6/72) = 16.527777…
  // z = (|1.5 − 10| − 0.5)/σ = 8/4.065437… = 1.967808…; p = erfc(z/√2) = 0.049090…
  const auto r = MannWhitneyU({1, 2, 3, 4}, {3, 5, 6, 7, 8});
  EXPECT_EQ(r.n_a, 4u);
  EXPECT_EQ(r.n_b, 5u);
  EXPECT_DOUBLE_EQ(r.u_a, 1.5);
  EXPECT_NEAR(r.sigma * r.sigma, 20.0 / 12.0 * (10.0 - 6.0 / 72.0), 1e-12);
  // 1e-6: the hand computation's 7 significant digits.
  EXPECT_NEAR(r.z, 1.967808, 1e-6);
  EXPECT_NEAR(r.p_value, 0.049090, 1e-6);
}

TEST(MannWhitneyU, SeparatedSamplesWithoutTies) {
  // U_a = 0, E[U] = 4.5, σ² = 9/12 · 7 = 5.25, z = 4/√5.25 = 1.745743…, p = 0.080856…
  const auto r = MannWhitneyU({1, 2, 3}, {4, 5, 6});
  EXPECT_DOUBLE_EQ(r.u_a, 0.0);
  EXPECT_NEAR(r.sigma, std::sqrt(5.25), 1e-12);
  EXPECT_NEAR(r.z, 1.745743, 1e-6);
  EXPECT_NEAR(r.p_value, 0.080856, 1e-6);
  // Symmetric in the sign of the shift.
  EXPECT_NEAR(MannWhitneyU({4, 5, 6}, {1, 2, 3}).p_value, r.p_value, 1e-15);
}

TEST(MannWhitneyU, AllTiedOrEmptyIsNoEvidence) {
  EXPECT_EQ(MannWhitneyU({2, 2, 2}, {2, 2}).p_value, 1.0);
  EXPECT_EQ(MannWhitneyU({}, {1, 2}).p_value, 1.0);
  // Identical samples: U = E[U], z clamped at 0 by the continuity correction.
  EXPECT_EQ(MannWhitneyU({1, 2, 3}, {1, 2, 3}).z, 0.0);
}

constexpr const char* kExperiment = R"toml(
name = "cmp"
seeds = [1]
[[scenes]]
id = "fake"
scenarios = ["squeeze"]
[scenes.params]
squeeze_N = 2.0
dt_s = 0.001
duration_s = 0.2
[[methods]]
id = "split"
[[methods]]
id = "iterative"
[series]
every = 1
)toml";

class CompareTest : public testing::ReportDbTest {
 protected:
  std::string Run(const std::string& toml, const std::string& code_version,
                  const std::string& name = "r.db") const {
    return RunInto(toml, name, code_version);
  }
};

const CompareRow* Find(const Comparison& c, const std::string& method, const std::string& metric) {
  for (const auto& r : c.rows) {
    if (r.method == method && r.metric == metric) return &r;
  }
  return nullptr;
}

TEST_F(CompareTest, TwoCodeVersionsInOneDatabase) {
  Run(kExperiment, "code-1");
  const std::string db = Run(kExperiment, "code-2");
  CompareOptions options;
  options.contender.db = db;
  const Comparison c = Compare(options);
  // The baseline defaults to the older code version, whose cells are no longer in `summary`.
  EXPECT_NE(c.baseline_name.find("@ code-1"), std::string::npos) << c.baseline_name;
  EXPECT_NE(c.contender_name.find("@ code-2"), std::string::npos) << c.contender_name;
  EXPECT_TRUE(c.only_baseline.empty());
  EXPECT_TRUE(c.only_contender.empty());
  const auto* f = Find(c, "split", "F_I_mean");
  ASSERT_NE(f, nullptr);
  EXPECT_NEAR(f->baseline, 2.0, 1e-9);   // the squeeze, recovered exactly by the split
  EXPECT_EQ(f->baseline, f->contender);  // deterministic scene and method
  const auto* t = Find(c, "split", "solve_ns_median");
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->samples, "samples");  // one repetition: the per-sample solve times
  EXPECT_EQ(t->n_baseline, 201u);    // t = 0, 1 ms, …, 0.2 s, every sample stored
  EXPECT_EQ(t->n_contender, 201u);

  options.list_versions = true;
  EXPECT_EQ(Compare(options).versions.size(), 2u);
}

TEST_F(CompareTest, ASlowerContenderIsARegression) {
  const std::string a = Run(kExperiment, "code-1", "a.db");
  const std::string b = Run(kExperiment, "code-1", "b.db");
  {
    // Slow the contender's split down tenfold (per sample and in its aggregates).
    ResultsDb w(b, ResultsDb::Mode::kReadWrite);
    const std::string split_cells =
        "(SELECT c.cell_id FROM cells c JOIN method_configs m USING (method_config_id) "
        "WHERE m.method = 'split')";
    w.Query("UPDATE series SET solve_ns = 10 * solve_ns + 1000 WHERE cell_id IN " + split_cells, {},
            false);
    w.Query(
        "UPDATE aggregates SET value = 10 * value + 1000 WHERE metric LIKE 'solve_ns%' AND "
        "cell_id IN " +
            split_cells,
        {}, false);
  }
  CompareOptions options;
  options.baseline.db = a;
  options.contender.db = b;
  const Comparison c = Compare(options);
  const auto* split = Find(c, "split", "solve_ns_median");
  ASSERT_NE(split, nullptr);
  ASSERT_NE(Find(c, "iterative", "F_I_mean"), nullptr);
  EXPECT_TRUE(split->regression);
  EXPECT_LT(split->p_value, 1e-10);  // 201 vs 201 samples, fully separated
  // The iterative cells were computed twice from the same inputs: same values.
  EXPECT_EQ(Find(c, "iterative", "F_I_mean")->baseline,
            Find(c, "iterative", "F_I_mean")->contender);
  EXPECT_GE(c.regressions, 1);
  std::ostringstream out;
  WriteComparison(c, options, "table", out);
  EXPECT_NE(out.str().find("SLOWER"), std::string::npos) << out.str();
}

TEST_F(CompareTest, RepetitionsAreTheTimingSamples) {
  // `repetitions` is a top-level key: put it before the first table.
  const std::string top = "repetitions = 3\n" + std::string(kExperiment);
  Run(top, "code-1");
  const std::string db = Run(top, "code-2");
  CompareOptions options;
  options.contender.db = db;
  const Comparison c = Compare(options);
  const auto* t = Find(c, "split", "solve_ns_median");
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->samples, "repetitions");
  EXPECT_EQ(t->n_baseline, 3u);
  EXPECT_EQ(t->n_contender, 3u);
  EXPECT_EQ(t->run, "seed=1");  // the rows collect the repetitions
}

TEST_F(CompareTest, OneCodeVersionOnlyIsAnError) {
  const std::string db = Run(kExperiment, "code-1");
  CompareOptions options;
  options.contender.db = db;
  EXPECT_THROW((void)Compare(options), InputError);
}

}  // namespace
}  // namespace wb
