/// \file
/// Integration test: the built `bench run experiments/smoke.toml` into a temporary database
/// (schema version, row counts, summary view, no failures, resume as a no-op), `bench query`
/// refusing writes, validation messages with file:line:col, shards merged with `bench merge`
/// equal to the unsharded run, and `bench report` in every format and with plots.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "framework/results/database.hpp"
#include "framework/scene.hpp"

namespace wb {
namespace {

struct Result {
  int exit_code = -1;
  std::string out;
  std::string err;
};

class RunCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("wb_run_cli_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  Result Bench(const std::string& args) const {
    const std::string err = Path("stderr.txt");
    const std::string cmd =
        "cd " + dir_.string() + " && " + std::string(WB_BENCH_PATH) + " " + args + " 2> " + err;
    Result r;
    FILE* pipe = popen(cmd.c_str(), "r");
    if (pipe == nullptr) return r;
    char buf[4096];
    while (std::size_t k = fread(buf, 1, sizeof buf, pipe)) r.out.append(buf, k);
    const int status = pclose(pipe);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream e(err);
    r.err.assign(std::istreambuf_iterator<char>(e), {});
    return r;
  }

  static std::string Smoke() { return std::string(WB_SOURCE_DIR) + "/experiments/smoke.toml"; }

  static long long Count(const std::string& db, const std::string& sql) {
    ResultsDb r(db, ResultsDb::Mode::kReadOnly);
    long long n = -1;
    r.Query(sql,
            [&](const auto&, const std::vector<DbValue>& v) { n = std::get<long long>(v[0]); });
    return n;
  }

  std::filesystem::path dir_;
};

#define WB_REQUIRE_SMOKE_SCENE()                                                                \
  if (FindScene(BuiltinScenes(), "random") == nullptr) {                                        \
    GTEST_SKIP() << "experiments/smoke.toml uses the random scene, which is not in this build"; \
  }

TEST_F(RunCliTest, SmokeExperimentFillsTheDatabase) {
  WB_REQUIRE_SMOKE_SCENE();
  const std::string db = Path("smoke.db");
  const Result r = Bench("run " + Smoke() + " --db " + db + " --progress lines");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("== smoke / random / aligned =="), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("== smoke / random / internal =="), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("truth"), std::string::npos);
  EXPECT_NE(r.err.find("progress: 100%"), std::string::npos) << r.err;

  ResultsDb check(db, ResultsDb::Mode::kReadOnly);
  EXPECT_EQ(check.SchemaVersion(), kSchemaVersion);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM experiments WHERE status = 'finished'"), 1);
  EXPECT_EQ(Count(db,
                  "SELECT COUNT(*) FROM experiments WHERE length(config_toml) > 0 AND "
                  "length(config_hash) = 64 AND git_commit <> ''"),
            1);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM scene_runs"), 2);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM method_configs"), 3);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM cells WHERE status = 'ok'"), 6);
  const long long samples = Count(db, "SELECT MIN(samples) FROM scene_runs");
  EXPECT_EQ(samples, 101);
  // series.every = 1: every sample of every cell.
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM series"),
            Count(db, "SELECT SUM(samples) FROM scene_runs") * 3);
  for (const char* metric :
       {"F_I_mean", "F_I_max", "T_I_mean", "T_I_max", "gamma_mean", "F_I_truth_mean",
        "T_I_truth_mean", "F_I_rmse", "T_I_rmse", "false_disagreement_rate",
        "plausibility_violation_max", "solve_ns_median", "solve_ns_p95", "samples", "failures"}) {
    EXPECT_EQ(Count(db, std::string("SELECT COUNT(*) FROM summary WHERE experiment = 'smoke' AND "
                                    "metric = '") +
                            metric + "'"),
              6)
        << metric;
  }
  EXPECT_EQ(Count(db, "SELECT COUNT(DISTINCT method) FROM summary"), 3);
  EXPECT_EQ(Count(db, "SELECT COUNT(DISTINCT scenario) FROM summary"), 2);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM summary WHERE metric = 'failures' AND value <> 0"), 0);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM failures"), 0);

  // The same command again is a no-op.
  const Result again = Bench("run " + Smoke() + " --db " + db + " --format none");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("computed 0 cells, 6 already stored"), std::string::npos) << again.err;
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM cells"), 6);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM summary WHERE metric = 'samples'"), 6);
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM experiments"), 2);
}

TEST_F(RunCliTest, QueryIsReadOnly) {
  { ResultsDb create(Path("q.db"), ResultsDb::Mode::kReadWrite); }
  const Result write = Bench("query \"DELETE FROM cells\" --db " + Path("q.db"));
  EXPECT_EQ(write.exit_code, 2);
  EXPECT_NE(write.err.find("refusing to run a statement that would modify the database"),
            std::string::npos)
      << write.err;
  const Result drop = Bench("query \"SELECT 1; DROP TABLE cells\" --db " + Path("q.db"));
  EXPECT_EQ(drop.exit_code, 2);
  EXPECT_EQ(Count(Path("q.db"), "SELECT COUNT(*) FROM sqlite_master WHERE name = 'cells'"), 1);
  const Result read =
      Bench("query \"SELECT COUNT(*) AS n FROM cells\" --format csv --db " + Path("q.db"));
  EXPECT_EQ(read.exit_code, 0) << read.err;
  EXPECT_EQ(read.out, "n\n0\n");
  const Result missing = Bench("query \"SELECT 1\" --db " + Path("nothing.db"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(Path("nothing.db")));
}

TEST_F(RunCliTest, QueryCsvAndTsvKeepEveryDigitAndWriteNullEmpty) {
  { ResultsDb create(Path("q.db"), ResultsDb::Mode::kReadWrite); }
  // 0.1 + 0.2 is 0.30000000000000004, which 6 significant digits would print as 0.3.
  for (const char* format : {"csv", "tsv"}) {
    const Result r = Bench(std::string("query \"SELECT 0.1 + 0.2 AS x, NULL AS y, 1.0/3 AS z\" ") +
                           "--format " + format + " --db " + Path("q.db"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const char sep = std::string(format) == "csv" ? ',' : '\t';
    EXPECT_EQ(r.out, std::string("x") + sep + "y" + sep + "z\n0.30000000000000004" + sep + sep +
                         "0.3333333333333333\n");
  }
  // The human table keeps its short form.
  const Result table = Bench("query \"SELECT NULL AS y\" --db " + Path("q.db"));
  EXPECT_NE(table.out.find("NULL"), std::string::npos) << table.out;
}

TEST_F(RunCliTest, ValidationReportsEveryProblemWithFileLineColumn) {
  std::ofstream(Path("bad.toml")) << "name = \"bad\"\n"
                                     "colour = 1\n"
                                     "seeds = 1.5\n"
                                     "[[scenes]]\n"
                                     "id = \"nowhere\"\n"
                                     "[[methods]]\n"
                                     "id = \"no_such_method\"\n";
  const Result r = Bench("run bad.toml --db " + Path("bad.db"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.toml:2:1: colour: unknown key"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bad.toml:3:9: seeds:"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(Path("bad.db"))) << "nothing may run before validation";

  std::ofstream(Path("ids.toml")) << "[[scenes]]\n"
                                     "id = \"nowhere\"\n"
                                     "[[methods]]\n"
                                     "id = \"no_such_method\"\n";
  const Result ids = Bench("run ids.toml --db " + Path("ids.db"));
  EXPECT_EQ(ids.exit_code, 2);
  EXPECT_NE(ids.err.find("ids.toml:2:6: scenes[0].id: unknown scene 'nowhere'"), std::string::npos)
      << ids.err;
  EXPECT_NE(ids.err.find("ids.toml:4:6: methods[0].id: unknown method 'no_such_method'"),
            std::string::npos)
      << ids.err;
  const Result set = Bench("run " + Smoke() + " --set series.every=-3 --db " + Path("s.db"));
  EXPECT_EQ(set.exit_code, 2);
  EXPECT_NE(set.err.find("--set series.every=-3: series.every"), std::string::npos) << set.err;
}

TEST_F(RunCliTest, MergedShardsEqualTheUnshardedRun) {
  WB_REQUIRE_SMOKE_SCENE();
  ASSERT_EQ(Bench("run " + Smoke() + " --db " + Path("all.db") + " --format none").exit_code, 0);
  ASSERT_EQ(
      Bench("run " + Smoke() + " --shard 0/2 --db " + Path("s0.db") + " --format none").exit_code,
      0);
  // The Slurm array variables never select a shard: a task resubmitted alone sees MIN = its
  // own id and COUNT = 1, so they cannot say which shard of how many it is.
  setenv("SLURM_ARRAY_TASK_ID", "1", 1);
  setenv("SLURM_ARRAY_TASK_MIN", "0", 1);
  setenv("SLURM_ARRAY_TASK_COUNT", "2", 1);
  const Result in_array = Bench("run " + Smoke() + " --db " + Path("env.db") + " --format none");
  ASSERT_EQ(
      Bench("run " + Smoke() + " --shard 1/2 --db " + Path("s1.db") + " --format none").exit_code,
      0);
  unsetenv("SLURM_ARRAY_TASK_ID");
  unsetenv("SLURM_ARRAY_TASK_MIN");
  unsetenv("SLURM_ARRAY_TASK_COUNT");
  ASSERT_EQ(in_array.exit_code, 0) << in_array.err;
  EXPECT_EQ(Count(Path("env.db"), "SELECT COUNT(*) FROM cells"), 6);  // every cell
  EXPECT_NE(in_array.err.find("note: in Slurm array task 1 without --shard: running every cell"),
            std::string::npos)
      << in_array.err;
  EXPECT_EQ(Count(Path("s0.db"), "SELECT COUNT(*) FROM cells"), 3);
  EXPECT_EQ(Count(Path("s1.db"), "SELECT COUNT(*) FROM cells"), 3);
  const Result merge = Bench("merge " + Path("merged.db") + " " + Path("s0.db") + " " +
                             Path("s1.db") + " " + Path("s1.db"));
  ASSERT_EQ(merge.exit_code, 0) << merge.err;
  const std::string sql =
      "\"SELECT experiment, run, scene, scenario, method, metric, value FROM summary WHERE metric "
      "NOT LIKE 'solve_ns%' ORDER BY 1, 2, 3, 4, 5, 6\" --format csv --db ";
  const Result merged = Bench("query " + sql + Path("merged.db"));
  const Result all = Bench("query " + sql + Path("all.db"));
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  EXPECT_GT(all.out.size(), 100U);
  EXPECT_EQ(merged.out, all.out);
  EXPECT_EQ(Count(Path("merged.db"), "SELECT COUNT(*) FROM series"),
            Count(Path("all.db"), "SELECT COUNT(*) FROM series"));
}

TEST_F(RunCliTest, ReportFormatsAndPlots) {
  WB_REQUIRE_SMOKE_SCENE();
  const std::string db = Path("r.db");
  ASSERT_EQ(Bench("run " + Smoke() + " --db " + db + " --format none").exit_code, 0);
  const Result md = Bench("report --db " + db + " --format markdown");
  ASSERT_EQ(md.exit_code, 0) << md.err;
  EXPECT_NE(md.out.find("### smoke / random / aligned"), std::string::npos) << md.out;
  EXPECT_NE(md.out.find("| pinv |"), std::string::npos) << md.out;
  const Result csv = Bench("report --db " + db + " --format csv --metrics F_I_mean,T_I_mean");
  ASSERT_EQ(csv.exit_code, 0) << csv.err;
  EXPECT_EQ(csv.out.rfind("experiment,scene,entry,scenario,method,runs,F_I_mean,T_I_mean,relation\n", 0), 0U)
      << csv.out;
  const Result html = Bench("report --db " + db + " --format html --by-run");
  EXPECT_NE(html.out.find("<table"), std::string::npos);
  const Result bad = Bench("report --db " + db + " --metrics F_I_meen");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("unknown metric 'F_I_meen'"), std::string::npos) << bad.err;
  const Result none = Bench("report --db " + db + " --experiment nope");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("experiments: smoke"), std::string::npos) << none.err;

  if (std::system("gnuplot --version > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "gnuplot is not installed (Debian package gnuplot-nox)";
  }
  const Result plots = Bench("report --db " + db + " --plots " + Path("plots"));
  ASSERT_EQ(plots.exit_code, 0) << plots.err;
  for (const char* name : {"smoke_random_aligned_seed=1_F_I", "smoke_random_internal_seed=1_T_I",
                           "smoke_random_aligned_seed=1_shares"}) {
    for (const char* ext : {".png", ".svg", ".gp", ".dat"}) {
      const auto file = dir_ / "plots" / (std::string(name) + ext);
      EXPECT_TRUE(std::filesystem::exists(file)) << file;
      if (std::filesystem::exists(file)) {
        EXPECT_GT(std::filesystem::file_size(file), 100U) << file;
      }
    }
  }
  // The HTML page in a directory, its figures' sources beside it.
  const Result page = Bench("report --db " + db + " --format html --out " + Path("html"));
  ASSERT_EQ(page.exit_code, 0) << page.err;
  std::ifstream in(dir_ / "html" / "report.html");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("<svg"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir_ / "html" / "plots" / "smoke_random_aligned_seed=1_F_I.gp"));
}

}  // namespace
}  // namespace wb
