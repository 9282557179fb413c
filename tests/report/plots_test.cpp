/// \file
/// Plots over databases the runner wrote with fake scenes and methods: every run of an entry is
/// drawn, titles name the entry, scenario and quantity, curves that coincide keep distinct
/// colour-blind-safe styles, the scene's reference is drawn as its own labelled curve, the
/// trajectory, applied wrench, γ(t) and energy shares are plotted from what the database
/// stores, and the scripts run from the directory they are written to.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "framework/report/report.hpp"
#include "framework/results/database.hpp"
#include "framework/results/reader.hpp"
#include "tests/report/report_test_support.hpp"

namespace wb {
namespace {

// A sweep of six runs (more than the four that were once plotted) with two methods that compute
// the same split (their curves coincide), and a second entry whose scene emits a reference.
constexpr const char* kPlots = R"toml(
name = "plots"
seeds = [1]

[[scenes]]
id = "fake"
scenarios = ["squeeze"]
[scenes.params]
squeeze_N = 1.0
[scenes.sweep]
dt_s = [0.01, 0.005, 0.0025]
duration_s = [0.05, 0.06]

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

class PlotsTest : public testing::ReportDbTest {
 protected:
  /// Writes the plots of `db` (scripts and data only unless `gnuplot` renders) into `name`.
  std::filesystem::path Plot(const std::string& db, const std::string& gnuplot = "true",
                             const std::string& name = "plots") const {
    PlotOptions plot;
    plot.directory = (dir_ / name).string();
    plot.formats = {"png"};
    plot.gnuplot = gnuplot;
    ResultsDb r(db, ResultsDb::Mode::kReadOnly);
    WritePlots(r, plot);
    return plot.directory;
  }

  /// The files of `dir` whose names end with `suffix`.
  static std::vector<std::filesystem::path> Files(const std::filesystem::path& dir,
                                                  const std::string& suffix) {
    std::vector<std::filesystem::path> out;
    for (const auto& f : std::filesystem::directory_iterator(dir)) {
      const std::string name = f.path().filename().string();
      if (name.size() >= suffix.size() &&
          name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
        out.push_back(f.path());
      }
    }
    std::sort(out.begin(), out.end());
    return out;
  }
};

/// The blocks of a .dat file: "# title" → rows of numbers.
std::map<std::string, std::vector<std::vector<double>>> DataBlocks(const std::string& text) {
  std::map<std::string, std::vector<std::vector<double>>> blocks;
  std::istringstream in(text);
  std::string line, title;
  while (std::getline(in, line)) {
    if (line.rfind("# ", 0) == 0) {
      title = line.substr(2);
      blocks[title];
    } else if (!line.empty()) {
      std::istringstream fields(line);
      std::vector<double> row;
      std::string field;
      while (fields >> field) row.push_back(std::strtod(field.c_str(), nullptr));
      blocks[title].push_back(row);
    }
  }
  return blocks;
}

TEST_F(PlotsTest, EveryRunOfAnEntryIsPlotted) {
  const auto dir = Plot(RunInto(kPlots));
  // Six runs of the sweep and one of the reference entry, each with its F_I(t) plot.
  EXPECT_EQ(Files(dir, "_F_I.gp").size(), 7U);
  PlotOptions limited;
  limited.directory = (dir_ / "limited").string();
  limited.gnuplot = "true";
  limited.max_runs = 2;
  ResultsDb r((dir_ / "r.db").string(), ResultsDb::Mode::kReadOnly);
  WritePlots(r, limited);
  EXPECT_EQ(Files(limited.directory, "_F_I.gp").size(), 3U);  // 2 of the sweep, 1 reference
}

TEST_F(PlotsTest, TitlesNameTheEntryScenarioAndQuantity) {
  const auto dir = Plot(RunInto(kPlots));
  std::set<std::string> titles;
  const std::regex multiplot_title("set multiplot layout [0-9]+,1 title \"([^\"]*)\"");
  for (const auto& gp : Files(dir, "_F_I.gp")) {
    const std::string text = ReadFile(gp);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(text, m, multiplot_title)) << gp;
    titles.insert(m[1]);
  }
  ASSERT_EQ(titles.size(), 7U);  // one per run: the sweep's runs are told apart by their labels
  for (const auto& t : titles) {
    EXPECT_NE(t.find(", squeeze \u2014 internal force F_I(t)"), std::string::npos) << t;
    EXPECT_EQ(t.find("plots_"), std::string::npos) << "a file name as the title: " << t;
  }
  // A run of the sweep names its swept values.
  EXPECT_EQ(std::count_if(titles.begin(), titles.end(),
                          [](const std::string& t) { return t.find("dt_s=") != t.npos; }),
            6);
}

TEST_F(PlotsTest, CurvesThatCoincideKeepDistinctColourBlindSafeStyles) {
  const auto dir = Plot(RunInto(kPlots));
  const auto scripts = Files(dir, "_F_I.gp");
  ASSERT_FALSE(scripts.empty());
  const std::string text = ReadFile(scripts.front());
  // Line types: no two alike, no yellow (unreadable on white: red and green high, blue low).
  const std::regex linetype(
      "set linetype ([0-9]+) lc rgb '#([0-9A-Fa-f]{6})' dt (\\S+) pt ([0-9]+)");
  std::set<std::string> colours, points;
  std::set<std::pair<std::string, std::string>> colour_dash;
  int count = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), linetype);
       it != std::sregex_iterator(); ++it) {
    ++count;
    const std::string rgb = (*it)[2];
    const int value = static_cast<int>(std::strtol(rgb.c_str(), nullptr, 16));
    const double r = ((value >> 16) & 0xFF) / 255.0, g = ((value >> 8) & 0xFF) / 255.0,
                 b = (value & 0xFF) / 255.0;
    EXPECT_FALSE(r > 0.8 && g > 0.8 && b < 0.5) << "yellow #" << rgb;
    colours.insert(rgb);
    colour_dash.insert({rgb, (*it)[3]});
    points.insert((*it)[4]);
  }
  // At least the seven colours of the palette; beyond them a colour comes back with another
  // dash pattern, and every line type has a marker of its own.
  EXPECT_GE(count, 7);
  EXPECT_GE(colours.size(), 7U);
  EXPECT_EQ(colour_dash.size(), static_cast<std::size_t>(count));
  EXPECT_EQ(points.size(), static_cast<std::size_t>(count));
  // The two methods (equal values) are drawn with different line types, and their markers at
  // different samples.
  const std::regex curve("with points lt ([0-9]+) notitle");
  std::vector<std::string> lts;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), curve);
       it != std::sregex_iterator(); ++it) {
    lts.push_back((*it)[1]);
  }
  ASSERT_EQ(lts.size(), 2U) << text;
  EXPECT_NE(lts[0], lts[1]);
  const std::regex every("every ([0-9]+)::([0-9]+) with points");
  std::set<std::string> offsets;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), every);
       it != std::sregex_iterator(); ++it) {
    offsets.insert((*it)[2]);
  }
  EXPECT_EQ(offsets.size(), 2U) << text;
}

TEST_F(PlotsTest, TheReferenceIsItsOwnLabelledDashedCurve) {
  const auto dir = Plot(RunInto(kPlots));
  int with_reference = 0;
  for (const auto& gp : Files(dir, "_F_I.gp")) {
    const std::string text = ReadFile(gp);
    const auto blocks = DataBlocks(ReadFile(gp.parent_path() / (gp.stem().string() + ".dat")));
    const auto ref = blocks.find("reference (not a truth)");
    if (ref == blocks.end()) continue;
    ++with_reference;
    EXPECT_NE(text.find("title \"reference (not a truth)\""), std::string::npos);
    EXPECT_NE(text.find("dt (2,4)"), std::string::npos) << "the reference is not dashed";
    ASSERT_FALSE(ref->second.empty());
    for (const auto& row : ref->second) EXPECT_DOUBLE_EQ(row.at(1), 3.0);  // the squeeze
    EXPECT_DOUBLE_EQ(blocks.at("truth").front().at(1), 3.0);               // the squeeze
  }
  EXPECT_EQ(with_reference, 1);  // only the entry whose scene emits one
}

TEST_F(PlotsTest, TrajectoryAppliedWrenchGammaAndEnergySharesArePlotted) {
  const auto dir = Plot(RunInto(kPlots));
  const auto trajectories = Files(dir, "_trajectory.dat");
  ASSERT_EQ(trajectories.size(), 7U);
  EXPECT_EQ(Files(dir, "_gamma.gp").size(), 7U);
  EXPECT_EQ(Files(dir, "_energy_shares.gp").size(), 7U);
  ASSERT_EQ(Files(dir, "_applied.dat").size(), 7U);
  // The fake scene moves p_x = t²/2 and turns at 0.1 rad/s (heading in degrees); the stored
  // pose is what the scene gave, so these agree to round-off.
  const auto traj = DataBlocks(ReadFile(trajectories.front()));
  ASSERT_EQ(traj.count("p_x"), 1U);
  ASSERT_EQ(traj.count("\u03c8"), 1U);
  EXPECT_EQ(traj.count("p_y"), 0U) << "a coordinate that stays 0 is left out";
  for (const auto& row : traj.at("p_x")) EXPECT_NEAR(row.at(1), 0.5 * row[0] * row[0], 1e-12);
  for (const auto& row : traj.at("\u03c8")) {
    EXPECT_NEAR(row.at(1), 0.1 * row[0] * 180.0 / 3.14159265358979323846, 1e-9);
  }
  // Applied forces: f_1 − f_2 = 2 × squeeze along x at every sample; torques and f_z stay 0.
  for (const auto& file : Files(dir, "_applied.dat")) {
    const auto applied = DataBlocks(ReadFile(file));
    ASSERT_EQ(applied.count("f_x,1"), 1U) << file;
    ASSERT_EQ(applied.count("f_x,2"), 1U) << file;
    EXPECT_EQ(applied.count("f_z,1"), 0U) << file;
    const auto& f1 = applied.at("f_x,1");
    const auto& f2 = applied.at("f_x,2");
    ASSERT_EQ(f1.size(), f2.size());
    const double squeeze = file.string().find("dt_s") != std::string::npos ? 1.0 : 3.0;
    for (std::size_t k = 0; k < f1.size(); ++k) {
      EXPECT_NEAR(f1[k].at(1) - f2[k].at(1), 2.0 * squeeze, 1e-12) << file;
    }
  }
}

TEST_F(PlotsTest, ScriptsRunFromTheDirectoryTheyAreWrittenTo) {
  const std::string db = RunInto(kPlots);
  const auto dir = Plot(db);
  for (const auto& gp : Files(dir, ".gp")) {
    EXPECT_EQ(ReadFile(gp).find(dir_.string()), std::string::npos)
        << gp << " names a file by its absolute path";
  }
  if (!testing::OnPath("gnuplot")) {
    GTEST_SKIP() << "gnuplot not installed (Debian package gnuplot-nox): scripts not run";
  }
  // Moved elsewhere, a script still re-renders its image.
  const std::filesystem::path moved = dir_ / "moved";
  std::filesystem::rename(dir, moved);
  const auto scripts = Files(moved, "_F_I.gp");
  ASSERT_FALSE(scripts.empty());
  const std::string stem = scripts.front().stem().string();
  const std::string command =
      "cd '" + moved.string() + "' && gnuplot '" + stem + ".gp' 2>/dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0);
  EXPECT_GT(std::filesystem::file_size(moved / (stem + ".png")), 1000U);
}

// An entry whose scene stores two signals in both scenarios, and one whose runs store none.
constexpr const char* kSignals = R"toml(
name = "signals"
seeds = [1]

[[scenes]]
id = "fake"
label = "sig"
scenarios = ["agree", "squeeze"]
[scenes.params]
duration_s = 0.05
dt_s = 0.01
signals = true

[[scenes]]
id = "fake"
label = "plain"
[scenes.params]
duration_s = 0.05
dt_s = 0.01

[[methods]]
id = "split"

[[methods]]
id = "iterative"

[series]
every = 1
)toml";

TEST_F(PlotsTest, EachSignalIsOneFigureWithOneCurvePerScenario) {
  const std::string db = RunInto(kSignals);
  const auto dir = Plot(db);
  // One figure per signal of the entry that has them, none for the other entry.
  const auto scripts = Files(dir, ".gp");
  std::vector<std::string> signal_scripts;
  for (const auto& gp : scripts) {
    if (gp.filename().string().find("_signal_") != std::string::npos) {
      signal_scripts.push_back(gp.filename().string());
    }
  }
  EXPECT_EQ(signal_scripts,
            (std::vector<std::string>{"signals_sig_signal_speed.gp", "signals_sig_signal_squeeze.gp"}));
  // The curves are the stored signals of the entry's two scene runs, one per scenario.
  ResultsDb r(db, ResultsDb::Mode::kReadOnly);
  std::map<std::string, long long> run_of;  // scenario → scene_run_id
  r.Query("SELECT scenario, scene_run_id FROM scene_runs WHERE scene_run_id IN (SELECT "
          "scene_run_id FROM scene_run_params WHERE name = 'signals' AND value = 'true')",
          [&](const auto&, const std::vector<DbValue>& v) {
            run_of[std::get<std::string>(v[0])] = std::get<long long>(v[1]);
          });
  ASSERT_EQ(run_of.size(), 2U);
  for (const auto& [signal, unit, index] :
       {std::tuple<std::string, std::string, std::size_t>{"speed", "m/s", 0},
        std::tuple<std::string, std::string, std::size_t>{"squeeze", "N", 1}}) {
    const std::string stem = "signals_sig_signal_" + signal;
    const auto blocks = DataBlocks(ReadFile(dir / (stem + ".dat")));
    ASSERT_EQ(blocks.size(), 2U) << stem;
    for (const auto& [scenario, run] : run_of) {
      ASSERT_EQ(blocks.count(scenario), 1U) << stem << " has no curve " << scenario;
      const auto stored = ReadRunSignals(r, run);
      ASSERT_EQ(stored.size(), 2U);
      const auto& points = stored[index].points;
      const auto& rows = blocks.at(scenario);
      ASSERT_EQ(rows.size(), 6U);  // samples at t = 0, 0.01, …, 0.05
      ASSERT_EQ(points.size(), rows.size());
      for (std::size_t k = 0; k < rows.size(); ++k) {
        EXPECT_EQ(rows[k].at(0), points[k].first);
        EXPECT_EQ(rows[k].at(1), points[k].second);
      }
    }
    // The speed signal is t; the squeeze is 0 (agree) or 2 N (squeeze) plus N(0, 0.1) noise.
    if (signal == "speed") {
      for (const auto& row : blocks.at("agree")) EXPECT_EQ(row.at(1), row.at(0));
    } else {
      for (const auto& row : blocks.at("squeeze")) EXPECT_NEAR(row.at(1), 2.0, 0.6);
    }
    const std::string text = ReadFile(dir / (stem + ".gp"));
    EXPECT_NE(text.find("set ylabel \"" + signal + " [" + unit + "]\""), std::string::npos)
        << text;
    EXPECT_NE(text.find("title \"agree\""), std::string::npos) << text;
    EXPECT_NE(text.find("title \"squeeze\""), std::string::npos) << text;
  }
  if (!testing::OnPath("gnuplot")) GTEST_SKIP() << "gnuplot not installed: images not rendered";
  PlotOptions svg;
  svg.directory = (dir_ / "svg").string();
  svg.formats = {"svg"};
  WritePlots(r, svg);
  // Two curves, each drawn as a key sample, a line and markers: the key names both.
  const std::string image = ReadFile(dir_ / "svg" / "signals_sig_signal_speed.svg");
  EXPECT_NE(image.find(">agree</text>"), std::string::npos);
  EXPECT_NE(image.find(">squeeze</text>"), std::string::npos);
}

TEST_F(PlotsTest, AVersion2DatabaseIsPlottedWithoutSignals) {
  const std::string db = RunInto(kSignals);
  const auto current = Plot(db, "true", "current");
  DowngradeToVersion2(db);
  const auto old = Plot(db, "true", "old");
  // The same figures and data, but those of the signals that the file does not have.
  std::vector<std::string> expected, got;
  for (const auto& f : Files(current, ".dat")) {
    if (f.filename().string().find("_signal_") == std::string::npos) {
      expected.push_back(f.filename().string());
    }
  }
  for (const auto& f : Files(old, ".dat")) got.push_back(f.filename().string());
  EXPECT_FALSE(expected.empty());
  EXPECT_EQ(got, expected);
  for (const auto& name : got) EXPECT_EQ(ReadFile(old / name), ReadFile(current / name)) << name;
}

}  // namespace
}  // namespace wb
