/// \file
/// The results database: schema version, read-only queries refusing writes, NaN stored as
/// NULL, one cell per key, reads not blocked by an open write transaction (WAL), opening a new
/// file another connection is locking, one experiment started twice at once, merge without
/// duplicates; input errors told apart from environment errors (a file that is not a database,
/// a damaged one); parameters stored as JSON and as rows, read back equal by the typed reader.

#include "framework/results/database.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "framework/core/error.hpp"
#include "framework/results/reader.hpp"

namespace wb {
namespace {

class DatabaseTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("wb_database_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Db(const std::string& name) const { return (dir_ / name).string(); }

  static CellRecord Cell(const std::string& key, double f_mean) {
    CellRecord c;
    c.cell_key = key;
    c.run.run_key = "run-1";
    c.run.scene = "fake";
    c.run.samples = 2;
    c.run.effectors = 2;
    c.run.code_version = "v";
    c.run.params = {{"dt_s", "0.001"}};
    c.method.config_key = "method-1";
    c.method.method = "split";
    c.method.params = {{"w", "0.5"}};
    c.code_version = "v";
    c.samples = 2;
    c.aggregates = {{"F_I_mean", f_mean}, {"F_I_inflation", std::nan("")}};
    return c;
  }

  static std::vector<std::vector<std::string>> Rows(ResultsDb& db, const std::string& sql) {
    std::vector<std::vector<std::string>> rows;
    db.Query(sql, [&](const auto&, const std::vector<DbValue>& v) {
      std::vector<std::string> row;
      row.reserve(v.size());
      for (const auto& x : v) row.push_back(FormatDbValue(x));
      rows.push_back(row);
    });
    return rows;
  }

  /// Turns the file into one written by a schema-version-2 build: version 3 only added the
  /// tables run_signals and run_series_signals.
  static void DowngradeToVersion2(const std::string& path) {
    ResultsDb db(path, ResultsDb::Mode::kReadWrite);
    db.Query(
        "DROP TABLE run_series_signals; DROP TABLE run_signals; UPDATE schema_info SET value = "
        "'2' WHERE key = 'schema_version'; PRAGMA user_version = 2",
        [](const auto&, const auto&) {}, false);
  }

  /// Commits a cell of run "run-1" with two signals over three samples; NaN at the last one.
  static void CommitCellWithSignals(ResultsDb& db, const std::string& key) {
    CellRecord cell = Cell(key, 1.0);
    cell.run.signals = {{"speed", "m/s", "object speed"}, {"e_o", "", "orientation error"}};
    std::vector<RunSeriesRow> rows(3);
    for (std::size_t k = 0; k < rows.size(); ++k) {
      rows[k].sample_index = static_cast<std::int64_t>(2 * k);
      rows[k].time_s = 0.1 * static_cast<double>(k);
      rows[k].signals = {1.5 * static_cast<double>(k), k == 2 ? std::nan("") : -0.25};
    }
    const std::int64_t stage = db.NewStage();
    db.StageRunSeries(stage, rows);
    db.CommitCell(cell, -1, stage);
  }

  std::filesystem::path dir_;
};

TEST_F(DatabaseTest, CreatesAVersionedSchemaInWalMode) {
  ResultsDb db(Db("a.db"), ResultsDb::Mode::kReadWrite);
  EXPECT_EQ(db.SchemaVersion(), kSchemaVersion);
  std::string mode;
  db.Query(
      "PRAGMA journal_mode",
      [&](const auto&, const std::vector<DbValue>& v) { mode = FormatDbValue(v[0]); }, false);
  EXPECT_EQ(mode, "wal");
  EXPECT_EQ(Rows(db, "SELECT value FROM schema_info WHERE key = 'schema_version'"),
            (std::vector<std::vector<std::string>>{{std::to_string(kSchemaVersion)}}));
  const auto columns = Rows(db, "SELECT name FROM pragma_table_info('summary') ORDER BY cid");
  std::vector<std::string> names;
  names.reserve(columns.size());
  for (const auto& r : columns) names.push_back(r[0]);
  EXPECT_EQ(names, (std::vector<std::string>{"experiment", "entry", "run", "scene", "scenario",
                                             "method", "metric", "value"}));
}

TEST_F(DatabaseTest, ReadOnlyQueriesRefuseWrites) {
  { ResultsDb create(Db("q.db"), ResultsDb::Mode::kReadWrite); }
  ResultsDb db(Db("q.db"), ResultsDb::Mode::kReadOnly);
  auto none = [](const auto&, const auto&) {};
  for (const char* sql :
       {"DELETE FROM cells", "DROP TABLE cells", "INSERT INTO schema_info VALUES ('a', 'b')",
        "SELECT 1; UPDATE experiments SET name = 'x'", "PRAGMA user_version = 7",
        "CREATE TABLE t (x)"}) {
    try {
      db.Query(sql, none);
      ADD_FAILURE() << "not refused: " << sql;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("would modify the database"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_EQ(db.SchemaVersion(), kSchemaVersion);
  // The same check holds on a writable connection.
  ResultsDb writable(Db("q.db"), ResultsDb::Mode::kReadWrite);
  EXPECT_THROW(writable.Query("DELETE FROM cells", none), InputError);
  EXPECT_THROW(ResultsDb(Db("missing.db"), ResultsDb::Mode::kReadOnly), InputError);
}

TEST_F(DatabaseTest, StoresNanAsNullAndReplacesACellWithTheSameKey) {
  ResultsDb db(Db("c.db"), ResultsDb::Mode::kReadWrite);
  const std::int64_t stage = db.NewStage();
  SeriesRow row;
  row.F_I = std::nan("");
  row.T_I = 1.0;
  db.StageSeries(stage, {row});
  db.CommitCell(Cell("cell-1", 1.0), stage, -1);
  EXPECT_EQ(Rows(db, "SELECT value IS NULL FROM aggregates WHERE metric = 'F_I_inflation'"),
            (std::vector<std::vector<std::string>>{{"1"}}));
  EXPECT_EQ(Rows(db, "SELECT F_I IS NULL, T_I FROM series"),
            (std::vector<std::vector<std::string>>{{"1", "1"}}));
  db.CommitCell(Cell("cell-1", 2.0), -1, -1);
  EXPECT_EQ(Rows(db, "SELECT COUNT(*) FROM cells"), (std::vector<std::vector<std::string>>{{"1"}}));
  EXPECT_EQ(Rows(db, "SELECT value FROM aggregates WHERE metric = 'F_I_mean'"),
            (std::vector<std::vector<std::string>>{{"2"}}));
  EXPECT_EQ(Rows(db, "SELECT COUNT(*) FROM series"),
            (std::vector<std::vector<std::string>>{{"0"}}));
  EXPECT_EQ(Rows(db, "SELECT COUNT(*) FROM scene_runs"),
            (std::vector<std::vector<std::string>>{{"1"}}));
  EXPECT_EQ(db.CompletedCells({"cell-1", "cell-2"}), std::set<std::string>{"cell-1"});
}

TEST_F(DatabaseTest, ReadsDoNotWaitForAnOpenWriteTransaction) {
  ResultsDb writer(Db("w.db"), ResultsDb::Mode::kReadWrite);
  writer.CommitCell(Cell("cell-1", 1.0), -1, -1);
  auto none = [](const auto&, const auto&) {};
  writer.Query("BEGIN IMMEDIATE; UPDATE aggregates SET value = 5 WHERE metric = 'F_I_mean'", none,
               /*read_only=*/false);
  ResultsDb reader(Db("w.db"), ResultsDb::Mode::kReadOnly);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(Rows(reader, "SELECT value FROM aggregates WHERE metric = 'F_I_mean'"),
            (std::vector<std::vector<std::string>>{{"1"}}));
  // No wait for the busy timeout (60 s): the reader sees the last committed state.
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 30.0);
  writer.Query("COMMIT", none, false);
  EXPECT_EQ(Rows(reader, "SELECT value FROM aggregates WHERE metric = 'F_I_mean'"),
            (std::vector<std::vector<std::string>>{{"5"}}));
}

TEST_F(DatabaseTest, OpeningANewFileWaitsForAnotherConnectionsWriteLock) {
  // A connection holding the write lock of a new file still in rollback mode, as one that is
  // switching it to WAL does: SQLite does not call the busy handler for the switch, and opening
  // must wait for the lock rather than fail with "database is locked".
  const std::string path = Db("new.db");
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &other), SQLITE_OK);
  // Like any writer (bench sets one), the other connection waits for locks: its COMMIT needs
  // the exclusive lock, and the opener holds a shared one for the moment of each attempt to
  // switch to WAL. Without a busy timeout that COMMIT failed with SQLITE_BUSY when it fell in
  // such a moment (seen once in a loaded Release suite: the opener then waited its full 60 s).
  sqlite3_busy_timeout(other, 30000);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK);
  std::atomic<bool> opened{false};
  std::string error;
  std::thread opener([&] {
    try {
      ResultsDb db(path, ResultsDb::Mode::kReadWrite);
      opened = db.SchemaVersion() == kSchemaVersion;
    } catch (const std::exception& e) {  // a lock past the timeout is an EnvironmentError
      error = e.what();
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(sqlite3_exec(other, "COMMIT", nullptr, nullptr, nullptr), SQLITE_OK);
  opener.join();
  sqlite3_close(other);
  EXPECT_TRUE(opened) << error;
}

TEST_F(DatabaseTest, OneExperimentStartedTwiceAtOnceGetsTwoRows) {
  // Same name, host, shard and configuration, well within one millisecond of each other.
  ResultsDb db(Db("e.db"), ResultsDb::Mode::kReadWrite);
  ExperimentRecord r;
  r.name = "smoke";
  r.config_toml = "name = \"smoke\"";
  r.config_hash = "hash";
  r.host = "host";
  std::set<std::int64_t> ids;
  for (int k = 0; k < 5; ++k) ids.insert(db.BeginExperiment(r));
  EXPECT_EQ(ids.size(), 5u);
  EXPECT_EQ(Rows(db, "SELECT COUNT(DISTINCT started_at) FROM experiments"),
            (std::vector<std::vector<std::string>>{{"5"}}));
}

TEST_F(DatabaseTest, ACellInTwoSceneEntriesBelongsToBoth) {
  ResultsDb db(Db("a.db"), ResultsDb::Mode::kReadWrite);
  db.CommitCell(Cell("cell-1", 1.0), -1, -1);
  // Two entries whose sweeps cross at the same run share its cell.
  db.SetMembership("e", {{"cell-1", "seed=1", "split", 0, "m_sweep"},
                         {"cell-1", "seed=1", "split", 1, "alpha_sweep"}});
  EXPECT_EQ(Rows(db, "SELECT entry FROM summary WHERE metric = 'F_I_mean' ORDER BY entry"),
            (std::vector<std::vector<std::string>>{{"alpha_sweep"}, {"m_sweep"}}));
  // Membership is rewritten per (entry, cell): dropping one entry keeps the other.
  db.SetMembership("e", {{"cell-1", "seed=1", "split", 0, "m_sweep"}});
  EXPECT_EQ(Rows(db, "SELECT entry FROM summary WHERE metric = 'F_I_mean'"),
            (std::vector<std::vector<std::string>>{{"m_sweep"}}));
}

TEST_F(DatabaseTest, MergeAddsOnlyWhatIsMissing) {
  {
    ResultsDb a(Db("a.db"), ResultsDb::Mode::kReadWrite);
    a.CommitCell(Cell("cell-1", 1.0), -1, -1);
    a.SetMembership("e", {{"cell-1", "seed=1", "split", 0, "fake"}});
    ResultsDb b(Db("b.db"), ResultsDb::Mode::kReadWrite);
    b.CommitCell(Cell("cell-1", 1.0), -1, -1);
    b.CommitCell(Cell("cell-2", 3.0), -1, -1);
    b.SetMembership(
        "e", {{"cell-1", "seed=1", "split", 0, "fake"}, {"cell-2", "seed=2", "split", 1, "fake"}});
    TimingRecord t;
    t.benchmark = "split/n:2";
    t.method = "split";
    t.n = 2;
    t.recorded_at = "2026-01-01T00:00:00.000Z";
    b.WriteTimings({t});
  }
  ResultsDb out(Db("a.db"), ResultsDb::Mode::kReadWrite);
  EXPECT_EQ(out.MergeFrom(Db("b.db")), 1);
  EXPECT_EQ(out.MergeFrom(Db("b.db")), 0);
  EXPECT_EQ(Rows(out, "SELECT COUNT(*) FROM cells"),
            (std::vector<std::vector<std::string>>{{"2"}}));
  EXPECT_EQ(Rows(out, "SELECT COUNT(*) FROM scene_runs"),
            (std::vector<std::vector<std::string>>{{"1"}}));
  EXPECT_EQ(Rows(out, "SELECT COUNT(*) FROM timings"),
            (std::vector<std::vector<std::string>>{{"1"}}));
  EXPECT_EQ(
      Rows(out, "SELECT entry, run, value FROM summary WHERE metric = 'F_I_mean' ORDER BY run"),
      (std::vector<std::vector<std::string>>{{"fake", "seed=1", "1"}, {"fake", "seed=2", "3"}}));
  EXPECT_THROW((void)out.MergeFrom(Db("missing.db")), InputError);
}

TEST_F(DatabaseTest, AFileThatIsNotADatabaseIsAnEnvironmentError) {
  const std::string path = Db("notes.db");
  {
    std::ofstream out(path);
    out << "these are notes, not an SQLite database; long enough to fill a header.\n";
  }
  for (const auto mode : {ResultsDb::Mode::kReadOnly, ResultsDb::Mode::kReadWrite}) {
    try {
      ResultsDb db(path, mode);
      ADD_FAILURE() << "opened " << path;
    } catch (const EnvironmentError& e) {
      EXPECT_NE(std::string(e.what()).find("not a database"), std::string::npos) << e.what();
      EXPECT_NE(e.hint().find("damaged or not a WrenchBench database"), std::string::npos);
    }
  }
  // A missing file and bad SQL stay input errors.
  EXPECT_THROW(ResultsDb(Db("missing.db"), ResultsDb::Mode::kReadOnly), InputError);
  { ResultsDb create(Db("ok.db"), ResultsDb::Mode::kReadWrite); }
  ResultsDb db(Db("ok.db"), ResultsDb::Mode::kReadOnly);
  EXPECT_THROW(db.Query("SELEKT 1", [](const auto&, const auto&) {}), InputError);
  EXPECT_THROW(db.Query("SELECT nope FROM cells", [](const auto&, const auto&) {}), InputError);
}

TEST_F(DatabaseTest, ADamagedDatabaseIsAnEnvironmentError) {
  const std::string path = Db("damaged.db");
  {
    ResultsDb db(path, ResultsDb::Mode::kReadWrite);
    for (int k = 0; k < 50; ++k) db.CommitCell(Cell("cell-" + std::to_string(k), k), -1, -1);
  }
  {
    ResultsDb checkpoint(path, ResultsDb::Mode::kReadWrite);  // the last close folds the WAL in
  }
  ASSERT_FALSE(std::filesystem::exists(path + "-wal") &&
               std::filesystem::file_size(path + "-wal") > 0);
  const auto size = std::filesystem::file_size(path);
  ASSERT_GT(size, 8192u);
  {
    // Every page after the first (the header and schema) overwritten with garbage.
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(4096);
    const std::string garbage(static_cast<std::size_t>(size) - 4096, '\x5a');
    f.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
  }
  try {
    ResultsDb db(path, ResultsDb::Mode::kReadOnly);
    const auto cells = ReadExperimentCells(db, "");
    const auto names = ReadExperimentNames(db);
    ADD_FAILURE() << "read " << cells.size() << " cells, " << names.size() << " experiments";
  } catch (const EnvironmentError& e) {
    EXPECT_NE(e.hint().find("damaged"), std::string::npos) << e.what();
  }
}

TEST_F(DatabaseTest, ParametersAsJsonAndAsRowsAgree) {
  ResultsDb db(Db("a.db"), ResultsDb::Mode::kReadWrite);
  CellRecord cell = Cell("cell-1", 1.0);
  // Text that JSON must escape: quotes, backslashes, control characters, non-ASCII.
  cell.run.params = {{"dt_s", "0.001"},
                     {"label", "a \"quoted\" \\ path\twith\ttabs\nand a line \x01 \xc2\xb5"}};
  db.CommitCell(cell, -1, -1);
  db.SetMembership("e", {{"cell-1", "seed=1", "split", 0, "fake"}});
  const auto cells = ReadExperimentCells(db, "e");
  ASSERT_EQ(cells.size(), 1u);
  const auto rows = ReadRunParams(db, {cells[0].scene_run_id});
  ASSERT_EQ(rows.count(cells[0].scene_run_id), 1u);
  EXPECT_EQ(rows.at(cells[0].scene_run_id), cell.run.params);
  const auto json = Rows(db, "SELECT params_json FROM scene_runs");
  ASSERT_EQ(json.size(), 1u);
  const auto parsed = nlohmann::json::parse(json[0][0]);
  const auto from_json = parsed.get<std::map<std::string, std::string>>();
  EXPECT_EQ(from_json, cell.run.params) << json[0][0];
  // The layout of the stored text stays what version 2 files hold: `{"k": "v", "k2": "v2"}`.
  EXPECT_EQ(json[0][0].rfind("{\"dt_s\": \"0.001\", \"label\": \"", 0), 0u) << json[0][0];
}

}  // namespace
}  // namespace wb

namespace wb {
namespace {

TEST_F(DatabaseTest, StoresTheObjectPoseAndTheAppliedWrenchOfARun) {
  ResultsDb db(Db("pose.db"), ResultsDb::Mode::kReadWrite);
  const std::int64_t stage = db.NewStage();
  RunSeriesRow row;
  row.time_s = 0.5;
  row.object_position = {1.0, 2.0, 3.0};
  row.object_heading = 0.25;
  row.alpha_f = row.alpha_t = row.beta = row.beta_lin = row.beta_rot = {0.5, 0.5};
  row.applied = {{1, 2, 3, 4, 5, 6}, {-1, -2, -3, -4, -5, -6}};
  db.StageRunSeries(stage, {row});
  db.CommitCell(Cell("cell-1", 1.0), -1, stage);
  EXPECT_EQ(Rows(db, "SELECT object_x, object_y, object_z, object_heading FROM run_series"),
            (std::vector<std::vector<std::string>>{{"1", "2", "3", "0.25"}}));
  EXPECT_EQ(Rows(db,
                 "SELECT effector, f_x, f_y, f_z, t_x, t_y, t_z FROM run_series_effectors "
                 "ORDER BY effector"),
            (std::vector<std::vector<std::string>>{{"0", "1", "2", "3", "4", "5", "6"},
                                                   {"1", "-1", "-2", "-3", "-4", "-5", "-6"}}));
}

TEST_F(DatabaseTest, AVersion2FileWrittenBeforeThePoseColumnsGainsThem) {
  {
    ResultsDb db(Db("old.db"), ResultsDb::Mode::kReadWrite);
    for (const char* column : {"object_x", "object_y", "object_z", "object_heading"}) {
      db.Query(
          std::string("ALTER TABLE run_series DROP COLUMN ") + column,
          [](const auto&, const auto&) {}, false);
    }
    db.Query(
        "ALTER TABLE run_series_effectors DROP COLUMN t_z", [](const auto&, const auto&) {}, false);
    // …and without the tables of version 3 (DowngradeToVersion2 would reopen it for writing).
    db.Query(
        "DROP TABLE run_series_signals; DROP TABLE run_signals; PRAGMA user_version = 2",
        [](const auto&, const auto&) {}, false);
  }
  {
    ResultsDb old(Db("old.db"), ResultsDb::Mode::kReadOnly);  // read as it is
    EXPECT_EQ(Rows(old,
                   "SELECT COUNT(*) FROM pragma_table_info('run_series') WHERE name LIKE "
                   "'object_%'"),
              (std::vector<std::vector<std::string>>{{"0"}}));
  }
  ResultsDb db(Db("old.db"), ResultsDb::Mode::kReadWrite);
  EXPECT_EQ(Rows(db,
                 "SELECT COUNT(*) FROM pragma_table_info('run_series') WHERE name LIKE "
                 "'object_%'"),
            (std::vector<std::vector<std::string>>{{"4"}}));
  EXPECT_EQ(Rows(db,
                 "SELECT COUNT(*) FROM pragma_table_info('run_series_effectors') WHERE name = "
                 "'t_z'"),
            (std::vector<std::vector<std::string>>{{"1"}}));
  const std::int64_t stage = db.NewStage();
  RunSeriesRow row;
  row.object_position = {1.0, 0.0, 0.0};
  db.StageRunSeries(stage, {row});
  db.CommitCell(Cell("cell-1", 1.0), -1, stage);
  EXPECT_EQ(Rows(db, "SELECT object_x FROM run_series"),
            (std::vector<std::vector<std::string>>{{"1"}}));
}

TEST_F(DatabaseTest, StoresTheSignalsOfASceneRunOnceInTheirOrder) {
  ResultsDb db(Db("s.db"), ResultsDb::Mode::kReadWrite);
  CommitCellWithSignals(db, "cell-1");
  // A second cell of the same run (another method) stores no second copy.
  CellRecord other = Cell("cell-2", 2.0);
  other.method.config_key = "method-2";
  db.CommitCell(other, -1, -1);
  const std::vector<StoredSignal> signals = ReadRunSignals(db, 1);
  ASSERT_EQ(signals.size(), 2U);
  EXPECT_EQ(signals[0].info.name, "speed");  // the scene's order, not the names'
  EXPECT_EQ(signals[0].info.unit, "m/s");
  EXPECT_EQ(signals[1].info.name, "e_o");
  EXPECT_EQ(signals[1].info.description, "orientation error");
  EXPECT_EQ(signals[0].points,
            (std::vector<std::pair<double, double>>{{0.0, 0.0}, {0.1, 1.5}, {0.2, 3.0}}));
  ASSERT_EQ(signals[1].points.size(), 3U);
  EXPECT_EQ(signals[1].points[0].second, -0.25);
  EXPECT_TRUE(std::isnan(signals[1].points[2].second));  // stored as NULL
  EXPECT_EQ(Rows(db, "SELECT COUNT(*) FROM run_series_signals"),
            (std::vector<std::vector<std::string>>{{"6"}}));
  EXPECT_TRUE(ReadRunSignals(db, 2).empty());  // no such run
}

TEST_F(DatabaseTest, AVersion2FileIsReadAsItIsMergedAndMigrated) {
  {
    ResultsDb db(Db("v2.db"), ResultsDb::Mode::kReadWrite);
    CommitCellWithSignals(db, "cell-1");
  }
  DowngradeToVersion2(Db("v2.db"));
  {
    ResultsDb old(Db("v2.db"), ResultsDb::Mode::kReadOnly);  // read as it is, not migrated
    EXPECT_EQ(old.SchemaVersion(), 2);
    EXPECT_TRUE(ReadRunSignals(old, 1).empty());
    EXPECT_EQ(Rows(old, "SELECT COUNT(*) FROM cells"),
              (std::vector<std::vector<std::string>>{{"1"}}));
  }
  {
    // Merged into a version-3 file: everything but the signals it does not have.
    ResultsDb out(Db("out.db"), ResultsDb::Mode::kReadWrite);
    EXPECT_EQ(out.MergeFrom(Db("v2.db")), 1);
    EXPECT_EQ(Rows(out, "SELECT COUNT(*) FROM run_series"),
              (std::vector<std::vector<std::string>>{{"3"}}));
    EXPECT_TRUE(ReadRunSignals(out, 1).empty());
  }
  // Opened for writing: migrated to version 3 in place, its rows kept, signals stored anew.
  ResultsDb db(Db("v2.db"), ResultsDb::Mode::kReadWrite);
  EXPECT_EQ(db.SchemaVersion(), kSchemaVersion);
  EXPECT_EQ(Rows(db, "SELECT value FROM schema_info WHERE key = 'schema_version'"),
            (std::vector<std::vector<std::string>>{{std::to_string(kSchemaVersion)}}));
  EXPECT_EQ(Rows(db, "SELECT COUNT(*) FROM run_series"),
            (std::vector<std::vector<std::string>>{{"3"}}));
  CellRecord cell = Cell("cell-3", 1.0);
  cell.run.run_key = "run-2";
  cell.run.signals = {{"speed", "m/s", "object speed"}};
  RunSeriesRow row;
  row.signals = {4.0};
  const std::int64_t stage = db.NewStage();
  db.StageRunSeries(stage, {row});
  db.CommitCell(cell, -1, stage);
  const auto signals = ReadRunSignals(db, 2);
  ASSERT_EQ(signals.size(), 1U);
  EXPECT_EQ(signals[0].points, (std::vector<std::pair<double, double>>{{0.0, 4.0}}));
}

TEST_F(DatabaseTest, MergeCopiesTheSignalsOfNewSceneRuns) {
  {
    ResultsDb shard(Db("shard.db"), ResultsDb::Mode::kReadWrite);
    CommitCellWithSignals(shard, "cell-1");
  }
  ResultsDb out(Db("out.db"), ResultsDb::Mode::kReadWrite);
  EXPECT_EQ(out.MergeFrom(Db("shard.db")), 1);
  EXPECT_EQ(out.MergeFrom(Db("shard.db")), 0);
  ResultsDb shard(Db("shard.db"), ResultsDb::Mode::kReadOnly);
  const auto merged = ReadRunSignals(out, 1);
  const auto original = ReadRunSignals(shard, 1);
  ASSERT_EQ(merged.size(), 2U);
  ASSERT_EQ(merged.size(), original.size());
  for (std::size_t k = 0; k < merged.size(); ++k) {
    EXPECT_EQ(merged[k].info.name, original[k].info.name);
    EXPECT_EQ(merged[k].info.unit, original[k].info.unit);
    ASSERT_EQ(merged[k].points.size(), 3U);
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(merged[k].points[i].first, original[k].points[i].first);
      EXPECT_TRUE(
          merged[k].points[i].second == original[k].points[i].second ||
          (std::isnan(merged[k].points[i].second) && std::isnan(original[k].points[i].second)));
    }
  }
}

}  // namespace
}  // namespace wb
