/// \file
/// Integration test of the built `bench report` and `bench timing` as a user sees them: the
/// walker experiment's default table fits 100 columns (COLUMNS=100) with units in its headings,
/// a narrower terminal names the columns left out, `--wide` shows them, the `--scenario`,
/// `--method` and `--run` filters select rows and say when they match nothing, `--format latex`
/// writes booktabs tables; `bench timing` writes colour codes only when asked or to a terminal.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace wb {
namespace {

struct Result {
  int exit_code = -1;
  std::string out;
  std::string err;
};

/// Display width in columns (UTF-8 continuation bytes take none).
std::size_t Width(const std::string& s) {
  std::size_t w = 0;
  for (unsigned char c : s) w += (c & 0xC0U) != 0x80U ? 1 : 0;
  return w;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

class ReportCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::filesystem::temp_directory_path() / ("wb_report_cli_" + std::to_string(getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    // The walker experiment as shipped, shortened to 4 s (twice the speed ramp) so that the test
    // stays quick.
    const Result run = Bench("run " + std::string(WB_SOURCE_DIR) +
                             "/experiments/walker.toml --set 'scenes[0].params.duration_s=4' "
                             "--db " +
                             Db() + " --progress none --format none");
    ASSERT_EQ(run.exit_code, 0) << run.err;
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(dir_); }

  static std::string Db() { return (dir_ / "walker.db").string(); }

  /// Runs `bench ARGS` with `env` in front (e.g. "COLUMNS=100"), stdout into a pipe.
  static Result Bench(const std::string& args, const std::string& env = "") {
    const std::string err = (dir_ / "stderr.txt").string();
    const std::string cmd = "cd " + dir_.string() + " && " + env + (env.empty() ? "" : " ") +
                            std::string(WB_BENCH_PATH) + " " + args + " 2> " + err;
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

  static std::filesystem::path dir_;
};

std::filesystem::path ReportCliTest::dir_;

TEST_F(ReportCliTest, TheDefaultTableFitsOneHundredColumnsWithUnits) {
  const Result r = Bench("report --db " + Db(), "COLUMNS=100");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const auto& line : Lines(r.out)) EXPECT_LE(Width(line), 100U) << line;
  // Every default column is shown (none left out), with its unit.
  EXPECT_EQ(r.out.find("not shown"), std::string::npos) << r.out;
  for (const char* heading :
       {"F_I mean", "T_I mean", "F_I rmse", "solve p50", "[N]", "[N m]", "[ns]"}) {
    EXPECT_NE(r.out.find(heading), std::string::npos) << heading << "\n" << r.out;
  }
  // Both scenarios, each method once per table.
  EXPECT_NE(r.out.find("walker / walker / turning"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("walker / walker / obstacle"), std::string::npos) << r.out;
}

TEST_F(ReportCliTest, ANarrowTerminalNamesTheColumnsLeftOutAndWideShowsMore) {
  const Result narrow = Bench("report --db " + Db(), "COLUMNS=60");
  ASSERT_EQ(narrow.exit_code, 0) << narrow.err;
  for (const auto& line : Lines(narrow.out)) EXPECT_LE(Width(line), 60U) << line;
  EXPECT_NE(narrow.out.find("not shown at 60 columns:"), std::string::npos) << narrow.out;
  EXPECT_NE(narrow.out.find("solve_ns_median"), std::string::npos) << narrow.out;

  const Result wide = Bench("report --db " + Db() + " --wide", "COLUMNS=60");
  ASSERT_EQ(wide.exit_code, 0) << wide.err;
  EXPECT_EQ(wide.out.find("not shown"), std::string::npos) << wide.out;
  for (const char* heading : {"F_I max", "false disagr", "plaus viol max", "solve p95"}) {
    EXPECT_NE(wide.out.find(heading), std::string::npos) << heading << "\n" << wide.out;
  }
}

TEST_F(ReportCliTest, FiltersSelectRowsAndSayWhenNothingMatches) {
  const Result r = Bench("report --db " + Db() + " --scenario obstacle --method pm,opt");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.find("turning"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\npm "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\nopt "), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("\npinv "), std::string::npos) << r.out;
  const Result run = Bench("report --db " + Db() + " --run seed=1 --method pinv");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("\npinv "), std::string::npos) << run.out;

  const Result none = Bench("report --db " + Db() + " --method nosuch");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("no results match --method nosuch"), std::string::npos) << none.err;
  EXPECT_NE(none.err.find("pinv"), std::string::npos) << none.err;  // names what there is
  const Result no_run = Bench("report --db " + Db() + " --run seed=7");
  EXPECT_EQ(no_run.exit_code, 2);
  EXPECT_NE(no_run.err.find("no results match --run seed=7"), std::string::npos) << no_run.err;
}

TEST_F(ReportCliTest, LatexIsBooktabsWithEscapedUnderscoresAndUnits) {
  const Result r = Bench("report --db " + Db() + " --format latex --scenario turning");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* part :
       {"\\begin{tabular}", "\\toprule", "\\midrule", "\\bottomrule", "F\\_I mean [N]",
        "T\\_I rmse [N m]", "solve p50 [ns]", "virtual\\_linkage"}) {
    EXPECT_NE(r.out.find(part), std::string::npos) << part << "\n" << r.out;
  }
  // No unescaped underscore outside a command: every '_' follows a backslash.
  for (std::size_t k = r.out.find('_'); k != std::string::npos; k = r.out.find('_', k + 1)) {
    EXPECT_EQ(r.out[k - 1], '\\') << r.out.substr(k < 20 ? 0 : k - 20, 40);
  }
}

TEST_F(ReportCliTest, TimingWritesColourOnlyWhenAskedOrToATerminal) {
  const std::string timing = "timing --methods pm --n 2 --no-db --benchmark_min_time=0.001";
  // Standard output is a pipe here: Google Benchmark's `auto` means no colour.
  const Result plain = Bench(timing, "TERM=xterm");
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_NE(plain.out.find("pm/n:2"), std::string::npos) << plain.out;
  EXPECT_EQ(plain.out.find('\x1b'), std::string::npos) << plain.out;
  const Result forced = Bench(timing + " --benchmark_color=true", "TERM=xterm");
  ASSERT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_NE(forced.out.find('\x1b'), std::string::npos) << forced.out;
  const Result off = Bench(timing + " --benchmark_color=false", "TERM=xterm");
  EXPECT_EQ(off.out.find('\x1b'), std::string::npos) << off.out;
  // --benchmark_out writes the file without escape codes as well.
  const std::string file = (dir_ / "timing.txt").string();
  const Result out = Bench(timing + " --benchmark_color=true --benchmark_out=" + file +
                           " --benchmark_out_format=console");
  ASSERT_EQ(out.exit_code, 0) << out.err;
  std::ifstream in(file);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(text.find("pm/n:2"), std::string::npos) << text;
  EXPECT_EQ(text.find('\x1b'), std::string::npos) << text;
}

}  // namespace
}  // namespace wb
