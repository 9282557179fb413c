/// \file
/// The four-UR5 plate scene's per-sample signals (‖τ‖, ‖e_p‖, e_o, ‖e_v‖, ‖h_int‖, ‖e_int‖ and
/// the welds' drift) as `bench run` stores them: once per scene run, equal to what the scene
/// records.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "framework/catalog.hpp"
#include "framework/experiment/experiment.hpp"
#include "framework/results/database.hpp"
#include "framework/results/reader.hpp"
#include "framework/runner/runner.hpp"
#include "framework/scene.hpp"

namespace wb {
namespace {

TEST(Ur5PlateSignals, StoredSignalsAreTheScenesOwn) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("wb_ur5_signals_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string db_path = (dir / "r.db").string();
  // 0.1 s of the eq. 18 study (h_int,d ≠ 0, so ‖e_int‖ is not ‖h_int‖), every 2nd sample
  // stored; two methods share the run.
  const ExperimentPlan plan = PlanExperiment(ParseExperiment(R"toml(
name = "ur5_signals"
seeds = [1]
[[scenes]]
id = "ur5_plate"
scenarios = ["g2"]
[scenes.params]
duration_s = 0.1
sample_period_s = 0.01
solver_iterations = 30
internal_demand_N = 5.0
[[methods]]
id = "pinv"
[[methods]]
id = "pm"
[series]
every = 2
)toml",
                                                             "ur5_signals.toml", {}),
                                             BuiltinMethods(), BuiltinScenes(), "test-code");
  RunOptions options;
  options.jobs = 1;
  options.progress = ProgressStyle::kNone;
  const RunResult result = RunExperiment(plan, BuiltinMethods(), BuiltinScenes(), db_path, options);
  ASSERT_EQ(result.outcome.cells_computed, 2);
  ASSERT_EQ(result.outcome.cells_failed, 0);

  ASSERT_EQ(plan.runs.size(), 1U);
  const SceneRunPlan& run = plan.runs.front();
  const auto scene = FindScene(BuiltinScenes(), run.scene)->create(run.values, "");
  std::vector<Sample> recorded;
  std::int64_t index = 0;
  scene->Record(run.seed, [&](const Sample& s) {
    if (index++ % 2 == 0) recorded.push_back(s);
    return true;
  });
  ASSERT_GE(recorded.size(), 5U);  // 10 samples, every 2nd stored
  ResultsDb db(db_path, ResultsDb::Mode::kReadOnly);
  const std::vector<StoredSignal> stored = ReadRunSignals(db, 1);
  const auto& infos = scene->info().signals;
  ASSERT_EQ(stored.size(), infos.size());
  for (std::size_t k = 0; k < infos.size(); ++k) {
    EXPECT_EQ(stored[k].info.name, infos[k].name);
    EXPECT_EQ(stored[k].info.unit, infos[k].unit);
    ASSERT_EQ(stored[k].points.size(), recorded.size()) << infos[k].name;
    for (std::size_t i = 0; i < recorded.size(); ++i) {
      EXPECT_EQ(stored[k].points[i].first, recorded[i].time_s);
      // Bit-identical: the scene is deterministic and SQLite stores the double as it is.
      EXPECT_EQ(stored[k].points[i].second, recorded[i].signals.at(k))
          << infos[k].name << " at t = " << recorded[i].time_s;
    }
  }
  // ‖τ‖ is never 0 while the arms hold the plate against gravity.
  EXPECT_GT(stored.front().points.back().second, 1.0);
  // One copy per scene run, though two cells share it.
  long long rows = 0;
  db.Query("SELECT COUNT(*) FROM run_series_signals",
           [&](const auto&, const std::vector<DbValue>& v) { rows = std::get<long long>(v[0]); });
  EXPECT_EQ(rows, static_cast<long long>(infos.size() * recorded.size()));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace wb
