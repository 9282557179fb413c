/// \file
/// Recorded-data input: strict CSV and grasp-description parsing, frame transforms, motion
/// derivatives and resampling (`bench analyze`).

#include "framework/recording/recording.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <sstream>

#include "framework/core/error.hpp"
#include "framework/recording/csv_table.hpp"
#include "framework/recording/savitzky_golay.hpp"

namespace wb {
namespace {

std::string ErrorText(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(CsvTableTest, ParsesNumbersAndEmptyCells) {
  const CsvTable t = CsvTable::Parse("a, b ,c\n1,2.5,\n# comment\n\n-3e2,+4,5\n", "x.csv");
  ASSERT_EQ(t.columns().size(), 3u);
  EXPECT_EQ(t.columns()[1], "b");
  ASSERT_EQ(t.rows(), 2u);
  EXPECT_DOUBLE_EQ(t.at(0, 1), 2.5);
  EXPECT_FALSE(t.present(0, 2));
  EXPECT_DOUBLE_EQ(t.at(1, 0), -300.0);
  EXPECT_DOUBLE_EQ(t.at(1, 1), 4.0);
  EXPECT_EQ(t.line_of(1), 5);
}

TEST(CsvTableTest, ReportsRowAndColumn) {
  const std::string e = ErrorText([] { CsvTable::Parse("a,b\n1,2\n3,x\n4,nan\n5\n", "r.csv"); });
  EXPECT_NE(e.find("r.csv:3:2: b: 'x' is not a finite number"), std::string::npos) << e;
  EXPECT_NE(e.find("r.csv:4:2: b: 'nan' is not a finite number"), std::string::npos) << e;
  EXPECT_NE(e.find("r.csv:5: row has 1 cells, header has 2"), std::string::npos) << e;
}

TEST(SavitzkyGolayTest, ExactOnPolynomials) {
  // A cubic is reproduced exactly by an order-3 fit, with its derivatives, also at the ends.
  const double dt = 0.01;
  Eigen::MatrixXd y(40, 1);
  for (int k = 0; k < 40; ++k) {
    const double t = k * dt;
    y(k, 0) = 1 + 2 * t - 3 * t * t + 0.5 * t * t * t;
  }
  const SavitzkyGolay sg(9, 3, dt);
  Eigen::MatrixXd v, d1, d2;
  sg.Apply(y, &v, &d1, &d2);
  for (int k = 0; k < 40; ++k) {
    const double t = k * dt;
    EXPECT_NEAR(v(k, 0), y(k, 0), 1e-10);
    EXPECT_NEAR(d1(k, 0), 2 - 6 * t + 1.5 * t * t, 1e-8);
    EXPECT_NEAR(d2(k, 0), -6 + 3 * t, 1e-6);
  }
}

constexpr const char* kDescription = R"(
[object]
mass_kg = 2.0
inertia_kg_m2 = [0.1, 0.2, 0.3]

[[sensor]]
name = "left"
position_m = [-0.5, 0.0, 0.0]
orientation_wxyz = [0.7071067811865476, 0.0, 0.0, 0.7071067811865476]  # sensor x = object y

[[sensor]]
name = "right"
position_m = [0.5, 0.0, 0.0]

[motion]
window = 11
order = 3

[processing]
gravity_m_per_s2 = [0.0, 0.0, -9.81]
compensate_handles = false
)";

TEST(RecordingDescriptionTest, ParsesAndRejectsUnknownKeys) {
  const RecordingDescription d = ParseRecordingDescription(kDescription, "g.toml");
  ASSERT_EQ(d.sensors.size(), 2u);
  EXPECT_EQ(d.sensors[0].name, "left");
  EXPECT_LT((d.sensors[0].rotation * Vector3d::UnitX() - Vector3d::UnitY()).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(d.object_inertia(2, 2), 0.3);
  const std::string e = ErrorText([] {
    ParseRecordingDescription("[[sensor]]\nname = \"a\"\nposition_m = [0, 0]\nmass = 3\n",
                              "g.toml");
  });
  EXPECT_NE(e.find("g.toml:3:14: sensor[0].position_m: expected an array of 3 numbers"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("g.toml:4:8: sensor[0].mass: unknown key"), std::string::npos) << e;
}

// A synthetic recording: the object translates with constant acceleration and turns at a
// constant rate about z; the sensors report constant wrenches in their own frames. Sensors at
// 1 kHz, motion capture at 200 Hz.
std::string SyntheticCsv(double duration_s, const Vector3d& acc_w, double omega_z) {
  std::ostringstream csv;
  csv.precision(17);
  csv << "time_s,left_fx_N,left_fy_N,left_fz_N,left_tx_Nm,left_ty_Nm,left_tz_Nm,"
         "right_fx_N,right_fy_N,right_fz_N,right_tx_Nm,right_ty_Nm,right_tz_Nm,"
         "object_px_m,object_py_m,object_pz_m,object_qw,object_qx,object_qy,object_qz,F_I_truth_"
         "N\n";
  const int steps = static_cast<int>(std::lround(duration_s * 1000));
  for (int k = 0; k <= steps; ++k) {
    const double t = k * 1e-3;
    csv << t << ",1,0,0,0,0,0.25,-2,0,0,0,0,0,";
    if (k % 5 == 0) {
      const Vector3d p = 0.5 * acc_w * t * t;
      const Eigen::Quaterniond q(Eigen::AngleAxisd(omega_z * t, Vector3d::UnitZ()));
      csv << p.x() << ',' << p.y() << ',' << p.z() << ',' << q.w() << ',' << q.x() << ',' << q.y()
          << ',' << q.z();
    } else {
      csv << ",,,,,,";
    }
    csv << ",0.5\n";
  }
  return csv.str();
}

TEST(RecordingTest, TransformsWrenchesAndRecoversMotion) {
  const RecordingDescription d = ParseRecordingDescription(kDescription, "g.toml");
  const Vector3d acc_w(0.4, -0.2, 0.0);
  const double omega_z = 0.5;
  const CsvTable t = CsvTable::Parse(SyntheticCsv(1.0, acc_w, omega_z), "rec.csv");
  const ProcessedRecording r = ProcessRecording(t, d);
  EXPECT_NEAR(r.motion_rate_hz, 200.0, 1e-6);
  EXPECT_NEAR(r.sensor_rate_hz, 1000.0, 1e-6);
  EXPECT_EQ(r.dropped_rows, 0);  // sensor and motion spans coincide (both start at 0, end at 1 s)
  ASSERT_EQ(r.samples.size(), 1001u);
  const Sample& s = r.samples[500];  // t = 0.5 s
  EXPECT_DOUBLE_EQ(s.time_s, 0.5);
  // Left sensor: f_s = (1, 0, 0) in a frame whose x is the object's y.
  EXPECT_LT((s.problem.h.col(0).head<3>() - Vector3d(0, 1, 0)).norm(), 1e-12);
  EXPECT_LT((s.problem.h.col(0).tail<3>() - Vector3d(0, 0, 0.25)).norm(), 1e-12);
  EXPECT_LT((s.problem.h.col(1).head<3>() - Vector3d(-2, 0, 0)).norm(), 1e-12);
  EXPECT_LT((s.problem.r.col(0) - Vector3d(-0.5, 0, 0)).norm(), 1e-15);
  // Twist in {o}: ω = (0, 0, 0.5); v_o = R_woᵀ a t. Quaternion components are sinusoids, fitted
  // by cubics over 11 samples (50 ms): the error is O((ω·50 ms)^4) ≈ 4e-7 of ω.
  ASSERT_TRUE(s.problem.has_twist);
  EXPECT_NEAR(s.problem.angular_velocity.z(), omega_z, 1e-5);
  EXPECT_NEAR(s.problem.angular_velocity.head<2>().norm(), 0.0, 1e-6);
  const Matrix3d R = Eigen::AngleAxisd(omega_z * 0.5, Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_LT((s.problem.linear_velocity - R.transpose() * acc_w * 0.5).norm(), 1e-6);
  EXPECT_DOUBLE_EQ(s.F_I_truth, 0.5);
  EXPECT_TRUE(std::isnan(s.T_I_truth));
  // Newton–Euler residual: f_o = (−2, 1, 0) against m a_o − m g_o: large, as it must be for
  // forces that do not match the motion — the check detects inconsistent inputs.
  EXPECT_GT(r.newton_euler_residual_rms, 1.0);
}

TEST(RecordingTest, HandleCompensationAddsWeight) {
  std::string desc = kDescription;
  desc.replace(desc.find("compensate_handles = false"), 26, "compensate_handles = true");
  desc.replace(
      desc.find("position_m = [0.5, 0.0, 0.0]"), 28,
      "position_m = [0.5, 0.0, 0.0]\nhandle_mass_kg = 0.5\nhandle_com_m = [0.6, 0.0, 0.0]");
  const RecordingDescription d = ParseRecordingDescription(desc, "g.toml");
  const ProcessedRecording r =
      ProcessRecording(CsvTable::Parse(SyntheticCsv(0.2, Vector3d::Zero(), 0.0), "rec.csv"), d);
  const Sample& s = r.samples[100];
  // At rest: the handle's weight 0.5 kg × 9.81 m/s² pulls down at 0.1 m beyond the sensor.
  EXPECT_LT((s.problem.h.col(1).head<3>() - Vector3d(-2, 0, -4.905)).norm(), 1e-9);
  EXPECT_LT((s.problem.h.col(1).tail<3>() - Vector3d(0, 0.4905, 0)).norm(), 1e-9);
}

TEST(RecordingTest, ReportsBadRowsWithTheirLine) {
  const RecordingDescription d = ParseRecordingDescription(kDescription, "g.toml");
  std::string csv = SyntheticCsv(0.2, Vector3d::Zero(), 0.0);
  // Line 4 is t = 0.002: make time go backwards there.
  std::istringstream in(csv);
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  lines[3].replace(0, 5, "0.000");
  lines[11].replace(lines[11].find(",1,0,0,"), 7, ",,0,0,");  // a sensor gap on line 12
  {  // t = 0.005 s (line 7) carries motion capture: make its quaternion non-unit (q_w = 0.5)
    std::vector<std::string> cells;
    std::stringstream row(lines[6]);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    cells[16] = "0.5";
    lines[6].clear();
    for (size_t k = 0; k < cells.size(); ++k) lines[6] += (k ? "," : "") + cells[k];
  }
  std::string bad;
  for (const auto& l : lines) bad += l + "\n";
  const std::string e = ErrorText([&] { ProcessRecording(CsvTable::Parse(bad, "rec.csv"), d); });
  EXPECT_NE(e.find("rec.csv:4: time_s: time is not strictly increasing"), std::string::npos) << e;
  // The empty cell is left_fx_N; the first filled one on the row is left_fy_N.
  EXPECT_NE(e.find("rec.csv:12: left_fx_N: missing value of sensor 'left' while left_fy_N on the "
                   "same row is filled"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("rec.csv:7: object_qw…object_qz: quaternion (object_qw, object_qx, object_qy, "
                   "object_qz) has norm 0.5"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("expected 1 within 0.001"), std::string::npos) << e;
}

TEST(RecordingTest, WrenchColumnsOfAnUnnamedSensorAreAnError) {
  // The description names only "left": the recording's "right" columns would be ignored.
  std::string desc = kDescription;
  desc.erase(desc.find("[[sensor]]\nname = \"right\""),
             std::string("[[sensor]]\nname = \"right\"\nposition_m = [0.5, 0.0, 0.0]\n").size());
  const RecordingDescription d = ParseRecordingDescription(desc, "g.toml");
  ASSERT_EQ(d.sensors.size(), 1u);
  const std::string e = ErrorText([&] {
    ProcessRecording(CsvTable::Parse(SyntheticCsv(0.2, Vector3d::Zero(), 0.0), "rec.csv"), d);
  });
  EXPECT_NE(e.find("rec.csv:1: right_fx_N: wrench column of a sensor 'right' that g.toml does not "
                   "name (it names left)"),
            std::string::npos)
      << e;
  EXPECT_EQ(e.find("right_fy_N"), std::string::npos) << "reported once per sensor: " << e;
}

TEST(RecordingTest, MissingColumnNamesTheOneFoundNearIt) {
  const RecordingDescription d = ParseRecordingDescription(kDescription, "g.toml");
  std::string csv = SyntheticCsv(0.2, Vector3d::Zero(), 0.0);
  csv.replace(csv.find("right_tz_Nm"), 11, "right_Tz_Nm");
  const std::string e = ErrorText([&] { ProcessRecording(CsvTable::Parse(csv, "rec.csv"), d); });
  EXPECT_NE(e.find("rec.csv:1: right_tz_Nm: missing column (sensor 'right' of g.toml) (found "
                   "'right_Tz_Nm', expected 'right_tz_Nm')"),
            std::string::npos)
      << e;
}

TEST(RecordingTest, MissingColumnsAreNamed) {
  const RecordingDescription d = ParseRecordingDescription(kDescription, "g.toml");
  const std::string e = ErrorText(
      [&] { ProcessRecording(CsvTable::Parse("time_s,left_fx_N\n0,1\n", "rec.csv"), d); });
  EXPECT_NE(e.find("right_tz_Nm: missing column"), std::string::npos) << e;
  EXPECT_NE(e.find("object_qw: missing column"), std::string::npos) << e;
}

}  // namespace
}  // namespace wb
