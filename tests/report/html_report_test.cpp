/// \file
/// The HTML page (`bench report --format html`): one self-contained file with a table per scene
/// entry and scenario, every plot inlined as SVG with ids of its own, the experiment's
/// provenance and the methods' catalogue entries; opened in headless Chromium it loads without
/// console errors and renders every table and figure (the screenshot is kept as a CI artefact).

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "framework/report/report.hpp"
#include "framework/results/database.hpp"
#include "tests/report/report_test_support.hpp"

namespace wb {
namespace {

constexpr const char* kPage = R"toml(
name = "page"
description = "two entries of the fake scene"
seeds = [1]

[[scenes]]
id = "fake"
scenarios = ["squeeze"]
[scenes.params]
squeeze_N = 1.0
duration_s = 0.05
[scenes.sweep]
dt_s = [0.01, 0.005]

[[scenes]]
id = "fake"
scenarios = ["squeeze"]
[scenes.params]
squeeze_N = 3.0
duration_s = 0.05
dt_s = 0.01
reference = true

[[methods]]
id = "split"

[[methods]]
id = "iterative"

[series]
every = 1
)toml";

/// Occurrences of `needle` in `text`.
std::size_t Count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

class HtmlReportTest : public testing::ReportDbTest {
 protected:
  /// Writes the page of a fresh database to dir_/report.html (figures in dir_/plots); returns
  /// its text.
  std::string WritePage() {
    db_ = RunInto(kPage);
    ReportOptions options;
    options.format = "html";
    options.scenes = &testing::FakeScenes();
    options.method_catalog = &testing::FakeMethods();
    options.plot_directory = (dir_ / "plots").string();
    std::ostringstream page;
    {
      ResultsDb r(db_, ResultsDb::Mode::kReadOnly);
      WriteReport(r, options, page);
    }
    std::ofstream((dir_ / "report.html").string()) << page.str();
    return page.str();
  }

  /// The number of SVG files rendered for the page.
  std::size_t SvgFiles() const {
    std::size_t n = 0;
    for (const auto& f : std::filesystem::directory_iterator(dir_ / "plots")) {
      n += f.path().extension() == ".svg" ? 1 : 0;
    }
    return n;
  }

  std::string db_;
};

TEST_F(HtmlReportTest, OnePageHoldsTablesFiguresProvenanceAndMethods) {
  if (!testing::OnPath("gnuplot")) {
    GTEST_SKIP() << "gnuplot not installed (Debian package gnuplot-nox): no figures to check";
  }
  const std::string page = WritePage();
  EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0U);
  EXPECT_EQ(Count(page, "<table class=\"results\">"), 2U);  // one per scene entry
  EXPECT_EQ(Count(page, "<caption>0 = below noise floor"), 2U);
  // Every rendered figure inline, none referenced.
  const std::size_t svgs = SvgFiles();
  EXPECT_GE(svgs, 3U * 7U);  // three runs with at least seven figures each
  EXPECT_EQ(Count(page, "<figure>"), svgs);
  EXPECT_EQ(Count(page, "<svg"), svgs);
  EXPECT_EQ(Count(page, "<?xml"), 0U);
  // Self-contained: no script, style sheet, image or link to another file.
  for (const char* outside :
       {"<script", "<link", "src=", "<img", "href=\"http", "href='http", "url(http", "@import"}) {
    EXPECT_EQ(Count(page, outside), 0U) << outside;
  }
  // Element ids are unique across the inlined figures (each SVG's own are prefixed), and every
  // reference to one points into the page.
  std::map<std::string, int> ids;
  const std::regex id_attr("\\sid=['\"]([^'\"]+)['\"]");
  for (auto it = std::sregex_iterator(page.begin(), page.end(), id_attr);
       it != std::sregex_iterator(); ++it) {
    ++ids[(*it)[1]];
  }
  EXPECT_GT(ids.size(), svgs);
  for (const auto& [id, n] : ids) EXPECT_EQ(n, 1) << "id '" << id << "' appears " << n << " times";
  const std::regex ref("(?:href=['\"]|url\\()#([^'\")]+)");
  for (auto it = std::sregex_iterator(page.begin(), page.end(), ref); it != std::sregex_iterator();
       ++it) {
    EXPECT_EQ(ids.count((*it)[1]), 1U) << "dangling reference #" << (*it)[1];
  }
  // Provenance from the `experiments` table: commit, compiler, host, times, effective TOML.
  ResultsDb r(db_, ResultsDb::Mode::kReadOnly);
  std::vector<std::string> record;
  r.Query("SELECT git_commit, compiler, host, started_at, finished_at FROM experiments",
          [&](const auto&, const std::vector<DbValue>& v) {
            for (const auto& x : v) record.push_back(FormatDbValue(x, ""));
          });
  ASSERT_EQ(record.size(), 5U);
  for (const auto& field : record) {
    ASSERT_FALSE(field.empty());
    EXPECT_NE(page.find(field), std::string::npos) << field;
  }
  EXPECT_NE(page.find("squeeze_N = 3.0"), std::string::npos) << "effective TOML missing";
  // The methods' catalogue entries.
  EXPECT_NE(page.find("fake split"), std::string::npos);
  EXPECT_NE(page.find("equal split of the resultant"), std::string::npos);
}

/// Runs `command`; returns its exit status and fills `err` with its standard error.
int RunCapturing(const std::string& command, const std::filesystem::path& err_file,
                 std::string* err) {
  const int rc = std::system((command + " 2>'" + err_file.string() + "'").c_str());
  std::ifstream in(err_file);
  std::stringstream text;
  text << in.rdbuf();
  *err = text.str();
  return rc;
}

TEST_F(HtmlReportTest, LoadsInHeadlessChromiumAndRendersEveryTableAndFigure) {
  std::string chromium;
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    if (testing::OnPath(name)) {
      chromium = name;
      break;
    }
  }
  if (chromium.empty()) {
    GTEST_SKIP() << "chromium not installed (Debian package chromium, which scripts/setup.sh "
                    "installs): the page is not opened in a browser";
  }
  if (!testing::OnPath("gnuplot")) GTEST_SKIP() << "gnuplot not installed: no figures";
  const std::string page = WritePage();
  const std::string flags =
      " --headless --disable-gpu --no-sandbox --hide-scrollbars "
      "--enable-logging=stderr --v=0 --user-data-dir='" +
      (dir_ / "profile").string() + "'";
  const std::string url = "'file://" + (dir_ / "report.html").string() + "'";

  // The DOM after loading: every table and figure of the file is an element of the page, and
  // the browser reported nothing on the console (script errors, failed loads, bad markup).
  std::string err;
  const std::filesystem::path dom_file = dir_ / "dom.html";
  ASSERT_EQ(RunCapturing(chromium + flags + " --dump-dom " + url + " >'" + dom_file.string() + "'",
                         dir_ / "dom.err", &err),
            0)
      << err;
  std::ifstream in(dom_file);
  std::stringstream dom;
  dom << in.rdbuf();
  EXPECT_EQ(Count(dom.str(), "<table class=\"results\">"), 2U);
  EXPECT_EQ(Count(dom.str(), "<table"), Count(page, "<table"));
  EXPECT_EQ(Count(dom.str(), "<svg"), SvgFiles());
  EXPECT_EQ(Count(dom.str(), "<figure>"), SvgFiles());
  std::istringstream lines(err);
  for (std::string line; std::getline(lines, line);) {
    EXPECT_EQ(line.find(":CONSOLE"), std::string::npos) << line;
  }

  // The screenshot, kept for CI; compared with one of an empty page of the same size: a page
  // that rendered its tables and figures compresses far worse than a blank one (measured:
  // about 250 kB against 5 kB at 1280 × 2400).
  std::filesystem::create_directories(WB_ARTIFACT_DIR);
  const std::filesystem::path shot = std::filesystem::path(WB_ARTIFACT_DIR) / "report_page.png";
  std::filesystem::remove(shot);
  ASSERT_EQ(RunCapturing(chromium + flags + " --window-size=1280,2400 --screenshot='" +
                             shot.string() + "' " + url + " >/dev/null",
                         dir_ / "shot.err", &err),
            0)
      << err;
  std::ofstream(dir_ / "blank.html") << "<!DOCTYPE html><html><body></body></html>\n";
  const std::filesystem::path blank = dir_ / "blank.png";
  ASSERT_EQ(
      RunCapturing(chromium + flags + " --window-size=1280,2400 --screenshot='" + blank.string() +
                       "' 'file://" + (dir_ / "blank.html").string() + "' >/dev/null",
                   dir_ / "blank.err", &err),
      0)
      << err;
  ASSERT_TRUE(std::filesystem::exists(shot));
  ASSERT_TRUE(std::filesystem::exists(blank));
  EXPECT_GT(std::filesystem::file_size(shot), 10 * std::filesystem::file_size(blank))
      << "the screenshot looks blank: " << shot;
}

}  // namespace
}  // namespace wb
