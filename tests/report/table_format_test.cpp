/// \file
/// The table renderers' pieces: the Student-t quantile behind the 95 % intervals, LaTeX
/// escaping, the terminal width and fitting a text table to it.

#include "framework/report/table_format.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace wb {
namespace {

TEST(TableFormat, StudentTQuantileMatchesTablesAndJoinsTheExpansion) {
  // Reference values t_{0.975, ν} (Abramowitz & Stegun Table 26.10, 5 digits).
  EXPECT_NEAR(StudentT975(1), 12.706, 1e-3);
  EXPECT_NEAR(StudentT975(2), 4.3027, 1e-3);
  EXPECT_NEAR(StudentT975(10), 2.2281, 1e-3);
  EXPECT_NEAR(StudentT975(40), 2.0211, 1e-4);  // the expansion beyond the table
  EXPECT_NEAR(StudentT975(60), 2.0003, 1e-4);
  EXPECT_NEAR(StudentT975(120), 1.9799, 1e-4);
  EXPECT_NEAR(StudentT975(1000000), 1.95996, 1e-4);
  // At the seam the expansion (ν = 31) continues the table (ν = 30) downwards.
  EXPECT_LT(StudentT975(31), StudentT975(30));
  EXPECT_GT(StudentT975(31), StudentT975(30) - 0.01);
  EXPECT_TRUE(std::isnan(StudentT975(0)));
}

TEST(TableFormat, SpreadIsTheSampleStandardDeviationAndTheTInterval) {
  const Spread s = SpreadOf({1.0, 2.0, 3.0, std::nan("")});  // NaN is left out
  EXPECT_EQ(s.n, 3);
  EXPECT_DOUBLE_EQ(s.mean, 2.0);
  EXPECT_DOUBLE_EQ(s.sd, 1.0);  // Σ(x − 2)² / (3 − 1) = 1
  EXPECT_NEAR(s.HalfWidth(), StudentT975(2) / std::sqrt(3.0), 1e-12);
  EXPECT_TRUE(std::isnan(SpreadOf({5.0}).sd));
}

TEST(TableFormat, LatexEscapesSpecialCharacters) {
  EXPECT_EQ(LatexEscape("F_I & 95% $x# {a} ~^\\ \u00b1"),
            "F\\_I \\& 95\\% \\$x\\# \\{a\\} \\textasciitilde{}\\textasciicircum{}"
            "\\textbackslash{} $\\pm$");
}

TEST(TableFormat, TerminalWidthReadsColumns) {
  setenv("COLUMNS", "123", 1);
  EXPECT_EQ(TerminalWidth(), 123U);
  setenv("COLUMNS", "wide", 1);  // not a number: as if unset
  const std::size_t fallback = TerminalWidth();
  unsetenv("COLUMNS");
  EXPECT_EQ(TerminalWidth(), fallback);
  if (isatty(STDOUT_FILENO) == 0) {
    EXPECT_EQ(fallback, 100U);
  }
}

TEST(TableFormat, TextTablesLeaveOutTheColumnsThatDoNotFit) {
  TextTable t;
  t.title = "t";
  t.headings = {{"method", ""}, {"runs", ""}, {"F_I mean", "N"}, {"solve p50", "ns"}};
  t.keys = {"method", "runs", "F_I_mean", "solve_ns_median"};
  t.rows = {{{"pm", "", ""}, {"1", "", ""}, {"0.5", "", ""}, {"91", "", ""}}};
  std::ostringstream narrow, wide;
  PrintTextTable(t, {24, SpreadStyle::kSd}, true, narrow);
  PrintTextTable(t, {0, SpreadStyle::kSd}, true, wide);
  // method(6) + 2 + runs(4) + 2 + F_I mean(8) = 22 fits 24; + 2 + solve p50(9) does not.
  const auto note = narrow.str().find("not shown at 24 columns:");
  ASSERT_NE(note, std::string::npos) << narrow.str();
  EXPECT_NE(narrow.str().find("solve_ns_median", note), std::string::npos) << narrow.str();
  EXPECT_NE(narrow.str().find("0.5"), std::string::npos) << narrow.str();
  EXPECT_EQ(narrow.str().find("[ns]"), std::string::npos) << narrow.str();
  std::istringstream lines(narrow.str());
  for (std::string line; std::getline(lines, line);) EXPECT_LE(line.size(), 24U) << line;
  EXPECT_NE(wide.str().find("F_I mean  solve p50"), std::string::npos) << wide.str();
  EXPECT_NE(wide.str().find("[N]"), std::string::npos) << wide.str();
}

}  // namespace
}  // namespace wb
