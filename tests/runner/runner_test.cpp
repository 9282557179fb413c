/// \file
/// The runner with fake scenes and methods: database contents, resume after an interruption,
/// finished runs as no-ops, --force, shards + merge equal to the unsharded run, failures and
/// exceptions recorded per cell, warm starts, NULL for NaN, and determinism across job counts.

#include "framework/runner/runner.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>

#include "framework/experiment/experiment.hpp"
#include "framework/results/database.hpp"
#include "framework/results/reader.hpp"
#include "framework/runner/aggregate.hpp"
#include "tests/runner/fake_plugins.hpp"

namespace wb {
namespace {

using testing::FakeMethods;
using testing::FakeScenes;

/// Metrics Summary() leaves out: the solve_ns_* timings, the only non-deterministic ones.
std::size_t TimingMetricCount() {
  std::size_t count = 0;
  for (const auto& name : AggregateMetricNames()) count += name.rfind("solve_ns", 0) == 0;
  return count;
}

constexpr const char* kExperiment = R"toml(
name = "fake_study"
seeds = [1, 2]

[[scenes]]
id = "fake"
[scenes.params]
duration_s = 0.2
dt_s = 0.001
squeeze_N = 3.0

[[methods]]
id = "split"

[[methods]]
id = "iterative"

[[methods]]
id = "flaky"
[methods.params]
every = 4

[series]
every = 2
)toml";

class RunnerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("wb_runner_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string Db(const std::string& name) const { return (dir_ / name).string(); }

  static ExperimentPlan Plan(const std::string& toml, const std::vector<std::string>& sets = {}) {
    return PlanExperiment(ParseExperiment(toml, "fake.toml", sets), FakeMethods(), FakeScenes(),
                          "test-code-1");
  }

  static RunOptions Options(int jobs = 2) {
    RunOptions o;
    o.jobs = jobs;
    o.progress = ProgressStyle::kNone;
    o.batch_samples = 37;  // not a divisor of the sample count: exercises partial batches
    return o;
  }

  static RunResult Run(const ExperimentPlan& plan, const std::string& db,
                       const RunOptions& options) {
    return RunExperiment(plan, FakeMethods(), FakeScenes(), db, options);
  }

  static long long Count(const std::string& db, const std::string& sql) {
    ResultsDb r(db, ResultsDb::Mode::kReadOnly);
    long long n = -1;
    r.Query(sql,
            [&](const auto&, const std::vector<DbValue>& v) { n = std::get<long long>(v[0]); });
    return n;
  }

  /// summary rows keyed by run|scene|scenario|method|metric, timings excluded (they vary).
  static std::map<std::string, std::string> Summary(const std::string& db,
                                                    const std::string& experiment = "fake_study") {
    ResultsDb r(db, ResultsDb::Mode::kReadOnly);
    std::map<std::string, std::string> rows;
    r.Query("SELECT run, scene, scenario, method, metric, value FROM summary WHERE experiment = '" +
                experiment + "' AND metric NOT LIKE 'solve_ns%'",
            [&](const auto&, const std::vector<DbValue>& v) {
              const std::string key = FormatDbValue(v[0]) + "|" + FormatDbValue(v[1]) + "|" +
                                      FormatDbValue(v[2]) + "|" + FormatDbValue(v[3]) + "|" +
                                      FormatDbValue(v[4]);
              EXPECT_EQ(rows.count(key), 0U) << "duplicate summary row " << key;
              char buf[40];
              if (const auto* d = std::get_if<double>(&v[5])) {
                std::snprintf(buf, sizeof buf, "%.12g", *d);
                rows[key] = buf;
              } else {
                rows[key] = FormatDbValue(v[5]);
              }
            });
    return rows;
  }

  std::filesystem::path dir_;
};

TEST_F(RunnerTest, WritesCellsAggregatesSeriesAndSummary) {
  const ExperimentPlan plan = Plan(kExperiment);
  // Both scenarios (none named: all of them) × 2 seeds = 4 runs; 3 methods.
  ASSERT_EQ(plan.runs.size(), 4U);
  ASSERT_EQ(plan.cell_count(), 12U);
  const RunResult result = Run(plan, Db("a.db"), Options());
  EXPECT_FALSE(result.interrupted);
  EXPECT_EQ(result.outcome.cells_computed, 12);
  EXPECT_EQ(result.outcome.cells_failed, 0);

  const std::string db = Db("a.db");
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM cells"), 12);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM scene_runs"), 4);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM method_configs"), 3);
  EXPECT_EQ(Count(db, "SELECT MIN(samples) FROM scene_runs"), 201);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM aggregates"),
            12 * static_cast<long long>(AggregateMetricNames().size()));
  // every = 2: samples 0, 2, …, 200 → 101 rows per cell and per run.
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM series"), 12 * 101);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM run_series"), 4 * 101);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM run_series_effectors"), 4 * 101 * 2);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM experiments WHERE status = 'finished'"), 1);

  const auto summary = Summary(db);
  EXPECT_EQ(summary.size(), 12 * (AggregateMetricNames().size() - TimingMetricCount()));
  // The equal split recovers the injected squeeze exactly.
  EXPECT_EQ(summary.at("seed=1|fake|squeeze|split|F_I_mean"), "3");
  EXPECT_EQ(summary.at("seed=1|fake|squeeze|split|F_I_truth_mean"), "3");
  EXPECT_EQ(summary.at("seed=1|fake|squeeze|split|F_I_rmse"), "0");
  EXPECT_EQ(summary.at("seed=2|fake|agree|split|false_disagreement_rate"), "0");
  EXPECT_EQ(summary.at("seed=1|fake|agree|split|samples"), "201");
  EXPECT_EQ(summary.at("seed=1|fake|agree|split|failures"), "0");
  // flaky fails every 4th of 201 samples.
  EXPECT_EQ(summary.at("seed=1|fake|agree|flaky|failures"), "50");
  EXPECT_EQ(summary.at("seed=1|fake|agree|iterative|iterations_mean"), "3");
  // Inflation is undefined where the truth is zero: NaN is stored as NULL.
  EXPECT_EQ(summary.at("seed=1|fake|agree|split|F_I_inflation"), "NULL");
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM failures WHERE message = 'flaky failure'"), 4);
  EXPECT_EQ(Count(db, "SELECT SUM(count) FROM failures WHERE message = 'flaky failure'"), 200);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM series WHERE status = 'failed' AND F_I IS NULL"),
            Count(db, "SELECT COUNT(*) FROM series WHERE status = 'failed'"));
}

// A method's one-time setup (Prepare for the first sample's n) is reported as solve_ns_setup
// and is not in the per-sample solve times: the fake sleeps kSlowSetupMs in Prepare, while each
// of its decompositions takes microseconds (the bound leaves a machine's scheduling delays
// two orders of magnitude of room).
TEST_F(RunnerTest, OneTimeSetupIsTimedApartFromTheSamples) {
  const ExperimentPlan plan = Plan(R"toml(
name = "setup_study"
seeds = [1]
[[scenes]]
id = "fake"
scenarios = ["agree"]
[scenes.params]
duration_s = 0.05
dt_s = 0.001
[[methods]]
id = "slow_setup"
)toml");
  const std::string db = Db("setup.db");
  Run(plan, db, Options());
  ResultsDb r(db, ResultsDb::Mode::kReadOnly);
  std::map<std::string, double> metrics;
  r.Query("SELECT metric, value FROM summary WHERE experiment = 'setup_study'",
          [&](const auto&, const std::vector<DbValue>& v) {
            if (const auto* d = std::get_if<double>(&v[1])) {
              metrics[FormatDbValue(v[0])] = *d;
            }
          });
  const double setup_ns = 1e6 * testing::kSlowSetupMs;
  EXPECT_GE(metrics.at("solve_ns_setup"), setup_ns);
  EXPECT_LT(metrics.at("solve_ns_max"), 0.5 * setup_ns);
}

TEST_F(RunnerTest, WarmStartsIterativeMethodsOnTimeSeries) {
  testing::g_warm_start_enabled = 0;
  Run(Plan(kExperiment), Db("w.db"), Options(1));
  EXPECT_EQ(testing::g_warm_start_enabled.load(), 4);  // one per scene run
}

TEST_F(RunnerTest, FinishedRunIsANoOpAndForceRecomputes) {
  const ExperimentPlan plan = Plan(kExperiment);
  Run(plan, Db("n.db"), Options());
  const auto before = Summary(Db("n.db"));
  const RunResult again = Run(plan, Db("n.db"), Options());
  EXPECT_EQ(again.outcome.cells_computed, 0);
  EXPECT_EQ(again.outcome.cells_skipped, 12);
  RunOptions force = Options();
  force.force = true;
  const RunResult forced = Run(plan, Db("n.db"), force);
  EXPECT_EQ(forced.outcome.cells_computed, 12);
  EXPECT_EQ(Count(Db("n.db"), "SELECT COUNT(*) FROM cells"), 12);
  EXPECT_EQ(Count(Db("n.db"), "SELECT COUNT(*) FROM series"), 12 * 101);
  EXPECT_EQ(Summary(Db("n.db")), before);
}

TEST_F(RunnerTest, InterruptedRunResumesToTheSameAggregatesWithoutDuplicates) {
  const ExperimentPlan plan = Plan(kExperiment);
  Run(plan, Db("reference.db"), Options());

  std::atomic<bool> stop{false};
  RunOptions interrupted = Options(1);
  interrupted.stop = &stop;
  interrupted.on_cell_committed = [&](std::int64_t committed) {
    if (committed >= 4) stop = true;  // like Ctrl-C in the middle of the second scene run
  };
  const RunResult first = Run(plan, Db("r.db"), interrupted);
  EXPECT_TRUE(first.interrupted);
  EXPECT_GE(first.outcome.cells_computed, 4);
  EXPECT_LT(first.outcome.cells_computed, 12);
  // Only whole cells are stored: every stored cell has all its series and aggregates.
  const long long stored = Count(Db("r.db"), "SELECT COUNT(*) FROM cells");
  EXPECT_EQ(stored, first.outcome.cells_computed);
  EXPECT_EQ(Count(Db("r.db"), "SELECT COUNT(*) FROM series"), stored * 101);
  EXPECT_EQ(Count(Db("r.db"), "SELECT COUNT(*) FROM experiments WHERE status = 'interrupted'"), 1);

  const RunResult second = Run(plan, Db("r.db"), Options());
  EXPECT_FALSE(second.interrupted);
  EXPECT_EQ(second.outcome.cells_skipped, stored);
  EXPECT_EQ(second.outcome.cells_computed, 12 - stored);
  EXPECT_EQ(Count(Db("r.db"), "SELECT COUNT(*) FROM cells"), 12);
  EXPECT_EQ(Count(Db("r.db"), "SELECT COUNT(*) FROM series"), 12 * 101);
  EXPECT_EQ(Count(Db("r.db"), "SELECT COUNT(*) FROM scene_runs"), 4);
  EXPECT_EQ(Count(Db("r.db"), "SELECT COUNT(*) FROM run_series"), 4 * 101);
  EXPECT_EQ(Summary(Db("r.db")), Summary(Db("reference.db")));
}

TEST_F(RunnerTest, ShardsMergeIntoTheUnshardedRun) {
  const ExperimentPlan plan = Plan(kExperiment);
  Run(plan, Db("all.db"), Options());
  long long sharded_cells = 0;
  for (int i = 0; i < 3; ++i) {
    RunOptions o = Options(1);
    o.shard = ShardSpec{i, 3};
    const RunResult r = Run(plan, Db("shard" + std::to_string(i) + ".db"), o);
    EXPECT_EQ(r.outcome.cells_in_shard, 4);
    sharded_cells += r.outcome.cells_computed;
  }
  EXPECT_EQ(sharded_cells, 12);
  {
    ResultsDb merged(Db("merged.db"), ResultsDb::Mode::kReadWrite);
    EXPECT_EQ(merged.MergeFrom(Db("shard0.db")), 4);
    EXPECT_EQ(merged.MergeFrom(Db("shard1.db")), 4);
    EXPECT_EQ(merged.MergeFrom(Db("shard2.db")), 4);
    EXPECT_EQ(merged.MergeFrom(Db("shard1.db")), 0);  // again: nothing new, no duplicates
  }
  EXPECT_EQ(Summary(Db("merged.db")), Summary(Db("all.db")));
  for (const char* table : {"cells", "scene_runs", "method_configs", "series", "run_series",
                            "run_series_effectors", "aggregates", "failures"}) {
    EXPECT_EQ(Count(Db("merged.db"), std::string("SELECT COUNT(*) FROM ") + table),
              Count(Db("all.db"), std::string("SELECT COUNT(*) FROM ") + table))
        << table;
  }
  EXPECT_EQ(Count(Db("merged.db"), "SELECT COUNT(*) FROM experiments"), 3);
}

TEST_F(RunnerTest, ParseShard) {
  EXPECT_EQ(ParseShard("2/5").index, 2);
  EXPECT_EQ(ParseShard("2/5").count, 5);
  EXPECT_THROW(ParseShard("5/5"), InputError);
  EXPECT_THROW(ParseShard("1"), InputError);
  EXPECT_THROW(ParseShard("a/b"), InputError);
}

TEST_F(RunnerTest, ExceptionsBecomeErrorCellsAndAreRetried) {
  const std::string toml = R"toml(
name = "fake_study"
[[scenes]]
id = "fake"
scenarios = ["squeeze"]
[scenes.params]
duration_s = 0.05
[[methods]]
id = "thrower"
[[methods]]
id = "split"
)toml";
  const RunResult r = Run(Plan(toml), Db("e.db"), Options());
  EXPECT_EQ(r.outcome.cells_computed, 2);
  EXPECT_EQ(r.outcome.cells_failed, 1);
  EXPECT_EQ(Count(Db("e.db"), "SELECT COUNT(*) FROM cells WHERE status = 'error'"), 1);
  EXPECT_EQ(Count(Db("e.db"),
                  "SELECT COUNT(*) FROM failures WHERE status = 'error' AND message "
                  "LIKE '%deliberate test exception%'"),
            1);
  const auto summary = Summary(Db("e.db"));
  EXPECT_EQ(summary.at("seed=1|fake|squeeze|thrower|samples"), "7");
  EXPECT_EQ(summary.at("seed=1|fake|squeeze|thrower|failures"), "1");
  EXPECT_EQ(summary.at("seed=1|fake|squeeze|split|failures"), "0");
  // Error cells are not "done": a re-run retries them (and only them).
  const RunResult again = Run(Plan(toml), Db("e.db"), Options());
  EXPECT_EQ(again.outcome.cells_computed, 1);
  EXPECT_EQ(Count(Db("e.db"), "SELECT COUNT(*) FROM cells"), 2);
}

TEST_F(RunnerTest, SceneFailureFailsItsCellsOnly) {
  const std::string toml = R"toml(
name = "fake_study"
[[scenes]]
id = "fake"
scenarios = ["agree"]
[scenes.sweep]
fail_at_s = [-1.0, 0.01]
[[methods]]
id = "split"
)toml";
  const RunResult r = Run(Plan(toml), Db("s.db"), Options());
  EXPECT_EQ(r.outcome.cells_computed, 2);
  EXPECT_EQ(r.outcome.cells_failed, 1);
  EXPECT_EQ(Count(Db("s.db"),
                  "SELECT COUNT(*) FROM failures WHERE message LIKE "
                  "'%deliberate scene failure%'"),
            1);
}

TEST_F(RunnerTest, ChangedParametersMakeNewCellsAndTheSummaryFollowsTheFile) {
  Run(Plan(kExperiment), Db("c.db"), Options());
  const RunResult changed =
      Run(Plan(kExperiment, {"scenes[0].params.squeeze_N=5.0"}), Db("c.db"), Options());
  // Only the squeeze scenario depends on squeeze_N... but every run's key holds all effective
  // parameters, so all 4 runs are new.
  EXPECT_EQ(changed.outcome.cells_computed, 12);
  const auto summary = Summary(Db("c.db"));
  EXPECT_EQ(summary.at("seed=1|fake|squeeze|split|F_I_mean"), "5");
  EXPECT_EQ(summary.size(), 12 * (AggregateMetricNames().size() - TimingMetricCount()));
  EXPECT_EQ(Count(Db("c.db"), "SELECT COUNT(*) FROM cells"), 24);  // the old ones are kept
}

TEST_F(RunnerTest, JobCountDoesNotChangeResults) {
  const ExperimentPlan plan = Plan(kExperiment);
  Run(plan, Db("j1.db"), Options(1));
  Run(plan, Db("j2.db"), Options(2));
  Run(plan, Db("j4.db"), Options(4));
  EXPECT_EQ(Summary(Db("j1.db")), Summary(Db("j2.db")));
  EXPECT_EQ(Summary(Db("j1.db")), Summary(Db("j4.db")));
}

TEST_F(RunnerTest, StoresTheScenesSignalsOncePerSceneRunAsRecorded) {
  // Two scenarios, two methods, every 3rd sample stored.
  const std::string toml = R"toml(
name = "fake_study"
seeds = [1]
[[scenes]]
id = "fake"
scenarios = ["agree", "squeeze"]
[scenes.params]
duration_s = 0.1
signals = true
[[methods]]
id = "split"
[[methods]]
id = "iterative"
[series]
every = 3
)toml";
  const ExperimentPlan plan = Plan(toml);
  Run(plan, Db("g.db"), Options());
  ResultsDb db(Db("g.db"), ResultsDb::Mode::kReadOnly);
  ASSERT_EQ(plan.runs.size(), 2U);
  for (const SceneRunPlan& run : plan.runs) {
    // The scene recorded again in memory: the stored values must be its signals exactly.
    std::vector<std::pair<double, std::vector<double>>> recorded;
    const SceneEntry* entry = FindScene(FakeScenes(), run.scene);
    ASSERT_NE(entry, nullptr);
    const auto scene = entry->create(run.values, "");
    std::int64_t index = 0;
    scene->Record(run.seed, [&](const Sample& s) {
      if (index++ % 3 == 0) recorded.emplace_back(s.time_s, s.signals);
      return true;
    });
    long long id = -1;
    db.Query("SELECT scene_run_id FROM scene_runs WHERE run_key = '" + run.run_key + "'",
             [&](const auto&, const std::vector<DbValue>& v) { id = std::get<long long>(v[0]); });
    const std::vector<StoredSignal> stored = ReadRunSignals(db, id);
    ASSERT_EQ(stored.size(), scene->info().signals.size());
    for (std::size_t k = 0; k < stored.size(); ++k) {
      EXPECT_EQ(stored[k].info.name, scene->info().signals[k].name);
      EXPECT_EQ(stored[k].info.unit, scene->info().signals[k].unit);
      EXPECT_EQ(stored[k].info.description, scene->info().signals[k].description);
      ASSERT_EQ(stored[k].points.size(), recorded.size()) << stored[k].info.name;
      for (std::size_t i = 0; i < recorded.size(); ++i) {
        EXPECT_EQ(stored[k].points[i].first, recorded[i].first);
        EXPECT_EQ(stored[k].points[i].second, recorded[i].second[k])
            << stored[k].info.name << " at sample " << 3 * i;
      }
    }
  }
  // Once per scene run, not per (run, method) cell: 2 runs x 2 signals x 34 stored samples.
  EXPECT_EQ(Count(Db("g.db"), "SELECT COUNT(*) FROM run_series_signals"), 2 * 2 * 34);
  EXPECT_EQ(Count(Db("g.db"), "SELECT COUNT(*) FROM run_signals"), 2 * 2);
  // A scene run whose samples carry no signals stores none.
  Run(Plan(toml, {"scenes[0].params.signals=false"}), Db("none.db"), Options());
  EXPECT_EQ(Count(Db("none.db"), "SELECT COUNT(*) FROM run_series_signals"), 0);
  EXPECT_EQ(Count(Db("none.db"), "SELECT COUNT(*) FROM run_signals"), 0);
}

TEST_F(RunnerTest, SplitsMethodsOfASingleRunAcrossWorkers) {
  const std::string toml = R"toml(
name = "fake_study"
[[scenes]]
id = "snapshot"
[[methods]]
id = "split"
[[methods]]
id = "iterative"
[[methods]]
id = "split"
label = "split_biased"
[methods.params]
bias_N = 0.5
)toml";
  const RunResult r = Run(Plan(toml), Db("p.db"), Options(2));
  EXPECT_EQ(r.outcome.cells_computed, 3);
  EXPECT_EQ(Count(Db("p.db"), "SELECT COUNT(*) FROM scene_runs"), 1);
  EXPECT_EQ(Count(Db("p.db"), "SELECT COUNT(*) FROM run_series"), 1);  // every = 10: sample 0
  EXPECT_EQ(Count(Db("p.db"), "SELECT effectors FROM scene_runs"), 3);
  const auto summary = Summary(Db("p.db"));
  EXPECT_EQ(summary.at("seed=1|snapshot||split_biased|samples"), "3");
}

}  // namespace
}  // namespace wb

namespace wb {
namespace {

// One ok sample of a two-effector cell and the decomposition the accumulator is handed.
struct CellFixture {
  CellFixture() {
    sample.problem.Resize(2);
    d.Resize(2);
  }
  Sample sample;
  Decomposition d;
  SampleMeasures m;
};

std::map<std::string, double> Metrics(const CellAccumulator& acc) {
  std::map<std::string, double> metrics;
  for (const auto& [name, value] : acc.Finish()) metrics[name] = value;
  return metrics;
}

// A sample a fallback solver answered is counted in `fallbacks` and timed in
// solve_ns_fallback_*, not in solve_ns_*: a cell's solve time then describes one solver. Its
// iterations (opt: the ipm's that stalled plus Ipopt's, another solver's count) are likewise
// kept out of iterations_mean/_max, which averaged 406.6 here before.
TEST(CellAccumulator, FallbackSamplesAreCountedAndTimedApart) {
  CellAccumulator acc{MeasureSpec{}};
  CellFixture f;
  const std::int64_t times[] = {100, 200, 300, 50000, 70000};
  for (int k = 0; k < 5; ++k) {
    f.d.fallback = k >= 3;
    f.d.backend = f.d.fallback ? "ipopt" : "ipm";
    f.d.iterations = f.d.fallback ? 1000 : 10 + k;
    acc.Add(f.sample, f.d, f.m, times[k]);
  }
  const auto metrics = Metrics(acc);
  EXPECT_EQ(metrics.at("samples"), 5);
  EXPECT_EQ(metrics.at("fallbacks"), 2);
  EXPECT_EQ(metrics.at("solve_ns_median"), 200);
  EXPECT_EQ(metrics.at("solve_ns_max"), 300);
  EXPECT_EQ(metrics.at("solve_ns_mean"), 200);
  EXPECT_EQ(metrics.at("solve_ns_fallback_median"), 50000);
  EXPECT_EQ(metrics.at("solve_ns_fallback_max"), 70000);
  EXPECT_EQ(metrics.at("iterations_mean"), 11);
  EXPECT_EQ(metrics.at("iterations_max"), 12);
  // Every metric Finish returns is a listed name.
  for (const auto& name : AggregateMetricNames()) EXPECT_EQ(metrics.count(name), 1U) << name;
}

// A solve that starts cold and one warm-started from the previous sample take different
// numbers of iterations, and iterations_max mixed the two: a cell's first, cold sample set it.
// iterations_cold_max, iterations_warm_mean and iterations_warm_max keep them apart (a
// warm-started sample's count includes a cold restart when its warm run failed); fallback
// samples are in neither. Without warm-started samples the warm metrics are NaN.
TEST(CellAccumulator, ColdAndWarmStartedIterationsAreKeptApart) {
  CellAccumulator acc{MeasureSpec{}};
  CellFixture f;
  const int iterations[] = {24, 9, 13, 7, 30};
  const bool warm[] = {false, true, true, true, true};
  for (int k = 0; k < 5; ++k) {
    f.d.warm_started = warm[k];
    f.d.fallback = k == 4;  // another solver answered: counted in neither
    f.d.iterations = iterations[k];
    acc.Add(f.sample, f.d, f.m, 100);
  }
  auto metrics = Metrics(acc);
  EXPECT_EQ(metrics.at("iterations_max"), 24);
  EXPECT_EQ(metrics.at("iterations_cold_max"), 24);
  EXPECT_EQ(metrics.at("iterations_warm_mean"), 29.0 / 3.0);
  EXPECT_EQ(metrics.at("iterations_warm_max"), 13);

  CellAccumulator cold_only{MeasureSpec{}};
  f.d.warm_started = false;
  f.d.fallback = false;
  f.d.iterations = 5;
  cold_only.Add(f.sample, f.d, f.m, 100);
  metrics = Metrics(cold_only);
  EXPECT_EQ(metrics.at("iterations_cold_max"), 5);
  EXPECT_TRUE(std::isnan(metrics.at("iterations_warm_mean")));
  EXPECT_TRUE(std::isnan(metrics.at("iterations_warm_max")));
}

}  // namespace
}  // namespace wb
