/// \file
/// Integration test: `bench analyze` on the shipped recording (made from the beam scene with
/// sensor noise and a different motion-capture rate) recovers the scene's ground truth within
/// what the noise allows, and writes the same database as simulated runs.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

std::string RunBench(const std::string& args, int* exit_code) {
  FILE* pipe = popen((std::string(WB_BENCH_PATH) + " " + args + " 2>&1").c_str(), "r");
  std::string out;
  char buf[4096];
  while (size_t k = fread(buf, 1, sizeof buf, pipe)) out.append(buf, k);
  const int status = pclose(pipe);
  *exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

class AnalyzeCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("wb_analyze_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    db_ = (dir_ / "r.db").string();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // summary rows of one method: metric -> value
  std::map<std::string, double> Summary(const std::string& method) {
    int code = 0;
    const std::string out = RunBench("query \"SELECT metric, value FROM summary WHERE method = '" +
                                         method + "'\" --format csv --db " + db_,
                                     &code);
    EXPECT_EQ(code, 0) << out;
    std::map<std::string, double> m;
    std::istringstream lines(out);
    std::string line;
    std::getline(lines, line);  // header
    while (std::getline(lines, line)) {
      const auto comma = line.find(',');
      if (comma == std::string::npos || line.substr(comma + 1).empty()) continue;  // NULL
      m[line.substr(0, comma)] = std::stod(line.substr(comma + 1));
    }
    return m;
  }

  std::filesystem::path dir_;
  std::string db_;
};

TEST_F(AnalyzeCliTest, RecoversBeamTruthWithinNoise) {
  const std::string data = std::string(WB_SOURCE_DIR) + "/experiments/data/";
  int code = 0;
  const std::string out = RunBench(
      "analyze " + data + "beam_noisy.csv --grasp " + data + "beam_noisy.toml --db " + db_ +
          " --methods pm,opt,beam2d --set methods.beam2d.params.out_of_plane=keep"
          " --progress none --format none",
      &code);
  ASSERT_TRUE(code == 0 || code == 1) << out;
  EXPECT_NE(out.find("motion capture at 120 Hz"), std::string::npos) << out;

  // Sensor noise σ_f = 0.05 N, σ_t = 0.005 N m per component (experiments/data/README.md).
  // F_I = ½(‖f_I,1‖ + ‖f_I,2‖) with f_I along the beam axis: its error is about the noise on
  // one axial component, σ_f; 3σ_f bounds the RMSE. T_I: the truth is 0 and the noise of the
  // two pure torques about z (σ_t each) plus the lever (1 m) times the transverse force noise
  // that opt may book as internal: 3 × 1 m × σ_f bounds it.
  for (const char* method : {"opt", "beam2d"}) {
    auto s = Summary(method);
    ASSERT_GT(s.count("F_I_rmse"), 0u) << method;
    EXPECT_GT(s["samples"], 2900) << method;
    EXPECT_LT(s["F_I_rmse"], 3 * 0.05) << method;
    EXPECT_LT(s["T_I_rmse"], 3 * 1.0 * 0.05) << method;
    // The 2 N squeeze less the axial load the translation puts on one effector (eq. 8).
    EXPECT_NEAR(s["F_I_truth_mean"], 1.77, 0.01) << "truth comes from the recording's columns";
    EXPECT_LE(s["failures"], 0.01 * s["samples"]) << method;
  }
  // The point-mass approximation neglects that forces induce torque [Donner2018 Sec. V-B]: it
  // books the opposing transverse forces of the rotation (and their torque) as internal.
  // Where the rotation is fastest its T_I reaches about 0.23 N m, against a truth of 0 and
  // against opt's and beam2d's noise-limited maxima of about 0.015 N m (3σ_t); 0.1 N m is 20σ_t.
  EXPECT_GT(Summary("pm")["T_I_max"], 0.1);
  EXPECT_LT(Summary("opt")["T_I_max"], 0.05);

  // Re-running the same command recomputes nothing: the cells are keyed by the files' hashes.
  const std::string again = RunBench(
      "analyze " + data + "beam_noisy.csv --grasp " + data + "beam_noisy.toml --db " + db_ +
          " --methods pm,opt,beam2d --set methods.beam2d.params.out_of_plane=keep"
          " --progress none --format none",
      &code);
  EXPECT_NE(again.find("computed 0 cells, 3 already stored"), std::string::npos) << again;
}

TEST_F(AnalyzeCliTest, BadRecordingIsReportedWithItsLine) {
  const auto csv = dir_ / "bad.csv";
  const auto grasp = dir_ / "g.toml";
  FILE* f = fopen(csv.c_str(), "w");
  fputs(
      "time_s,a_fx_N,a_fy_N,a_fz_N,a_tx_Nm,a_ty_Nm,a_tz_Nm,object_px_m,object_py_m,"
      "object_pz_m,object_qw,object_qx,object_qy,object_qz\n0,1,0,0,0,0,0,0,0,0,1,0,0,0\n"
      "0.01,1,0,0,0,0,0,0,0,0,2,0,0,0\n",
      f);
  fclose(f);
  f = fopen(grasp.c_str(), "w");
  fputs("[[sensor]]\nname = \"a\"\nposition_m = [0, 0, 0]\n", f);
  fclose(f);
  int code = 0;
  const std::string out = RunBench("analyze " + csv.string() + " --grasp " + grasp.string() +
                                       " --db " + db_ + " --progress none",
                                   &code);
  EXPECT_EQ(code, 2) << out;
  EXPECT_NE(out.find("bad.csv:3: object_qw…object_qz: quaternion (object_qw, object_qx, "
                     "object_qy, object_qz) has norm 2, expected 1 within 0.001"),
            std::string::npos)
      << out;
  EXPECT_FALSE(std::filesystem::exists(db_)) << "nothing is written for invalid input";
}

// The first 80 rows of the shipped recording with the sensor columns of all rows but the first
// emptied: one sensor row, motion capture on every 120 Hz row. The summary on stderr used to
// print "1 samples at nan Hz" (no sensor period exists); it now says there is no sensor rate.
TEST_F(AnalyzeCliTest, OneSensorRowHasNoRate) {
  const std::string data = std::string(WB_SOURCE_DIR) + "/experiments/data/";
  FILE* in = fopen((data + "beam_noisy.csv").c_str(), "r");
  ASSERT_NE(in, nullptr);
  const auto csv = dir_ / "one_sensor.csv";
  FILE* out_file = fopen(csv.c_str(), "w");
  char line[8192];
  int row = 0;
  bool sensor_kept = false;
  while (fgets(line, sizeof line, in) && row < 82) {
    std::string text(line);
    if (row++ >= 2) {  // after the comment and the header
      // Fields: time_s, 12 sensor columns, then the motion columns.
      std::vector<std::string> fields(1);
      for (const char ch : text.substr(0, text.find_last_not_of("\r\n") + 1)) {
        if (ch == ',') {
          fields.emplace_back();
        } else {
          fields.back() += ch;
        }
      }
      const bool sensor = !fields[1].empty();
      const bool motion = fields.size() > 13 && !fields[13].empty();
      if (sensor && sensor_kept) {
        if (!motion) continue;
        for (int c = 1; c <= 12; ++c) fields[static_cast<size_t>(c)].clear();
      }
      sensor_kept = sensor_kept || sensor;
      text.clear();
      for (size_t c = 0; c < fields.size(); ++c) text += (c ? "," : "") + fields[c];
      text += "\n";
    }
    fputs(text.c_str(), out_file);
  }
  fclose(in);
  fclose(out_file);
  int code = 0;
  const std::string out =
      RunBench("analyze " + csv.string() + " --grasp " + data +
                   "beam_noisy.toml --methods pinv --db " + db_ + " --progress none --format none",
               &code);
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("1 sample (a single sensor row, so no sensor rate), motion capture at 120 Hz"),
            std::string::npos)
      << out;
  EXPECT_EQ(out.find("nan"), std::string::npos) << out;
}

}  // namespace
