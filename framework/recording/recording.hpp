#pragma once
/// \file
/// Recorded sensor data for `bench analyze` (Donner2018 Sec. VI): force/torque sensors
/// between handles and object plus motion capture of the object, turned into samples in the
/// object frame {o} that every method and measure runs on.
///
/// Files:
/// - The **grasp description** (TOML) fixes each sensor's pose in {o}, optional handle masses,
///   the object's mass and inertia, the motion filter and gravity. See experiments/data/README.md.
/// - The **recording** (CSV, see CsvTable) has a header and one row per time stamp:
///   `time_s`; per effector `<name>_fx_N, <name>_fy_N, <name>_fz_N, <name>_tx_Nm, <name>_ty_Nm,
///   <name>_tz_Nm` — the wrench the sensor's object side applies to the object, in the sensor
///   frame, torque about the sensor origin; `object_px_m, object_py_m, object_pz_m,
///   object_qw, object_qx, object_qy, object_qz` — the pose of {o} in the world from motion
///   capture; optionally `F_I_truth_N, T_I_truth_Nm`. Sensor and motion groups may be sampled at
///   different rates: a group is either complete or empty on a row.
///
/// Processing (in this order):
/// 1. every sensor wrench is rotated into {o}: f = R_os f_s, t = R_os t_s, applied at r = p_os;
/// 2. object velocity, acceleration, angular velocity and angular acceleration come from the
///    motion capture by a Savitzky–Golay filter (window, order configurable), angular velocity in
///    {o} as ω = 2 vec(q* ⊗ q̇);
/// 3. motion quantities are interpolated linearly onto the sensor time stamps (the common rate);
///    sensor rows outside the motion-capture span are dropped and counted;
/// 4. optionally, the weight and inertial force of each handle mass that sits on the object side
///    of its sensor are added: f += m_h (g_o − a_h), t += (c_h − r) × m_h (g_o − a_h);
/// 5. the object's mass and inertia give a Newton–Euler consistency residual
///    ‖m (a_o − g_o) − f_o‖ (RMS over samples) reported with the results.

#include <cstdint>
#include <string>
#include <vector>

#include "framework/core/types.hpp"
#include "framework/scene.hpp"

namespace wb {

class CsvTable;

/// One force/torque sensor mount.
struct SensorMount {
  std::string name;                          ///< column prefix in the CSV
  Vector3d position = Vector3d::Zero();      ///< sensor origin in {o} [m] (the effector's r_i)
  Matrix3d rotation = Matrix3d::Identity();  ///< R_os: sensor axes in {o}
  double handle_mass_kg = 0.0;               ///< mass on the object side of the sensor [kg]
  Vector3d handle_com = Vector3d::Zero();    ///< its centre of mass in {o} [m]
};

/// The grasp description of a recording.
struct RecordingDescription {
  std::string source;                              ///< file it was read from
  std::vector<SensorMount> sensors;                ///< one per effector
  double object_mass_kg = 0.0;                     ///< for the Newton–Euler residual (0: skip)
  Matrix3d object_inertia = Matrix3d::Zero();      ///< [kg m²] in {o}
  Vector3d gravity_world = Vector3d(0, 0, -9.81);  ///< [m/s²] in the world frame
  bool compensate_handles = true;                  ///< apply step 4
  int filter_window = 11;                          ///< Savitzky–Golay window [samples], odd
  int filter_order = 3;                            ///< Savitzky–Golay polynomial order
};

/// Reads a grasp description; throws InputError with file:line:col for every problem.
RecordingDescription ReadRecordingDescription(const std::string& path);
/// Parses a grasp description from text (`source` names it in messages).
RecordingDescription ParseRecordingDescription(const std::string& text, const std::string& source);

/// A recording turned into object-frame samples.
struct ProcessedRecording {
  std::vector<Sample> samples;             ///< time-ordered, at the sensor rate
  std::int64_t dropped_rows = 0;           ///< sensor rows outside the motion-capture span
  double sensor_rate_hz = 0.0;             ///< median sensor rate (NaN for one sensor row)
  double motion_rate_hz = 0.0;             ///< median motion-capture rate
  double newton_euler_residual_rms = 0.0;  ///< step 5 [N], NaN without object mass
};

/// Validates the table against the description and processes it; throws InputError naming the
/// row (file line) of every problem: missing columns (with the nearest header column found),
/// wrench columns of a sensor the description does not name, non-monotonic time, partly filled
/// groups (naming the empty column and its sensor), non-unit quaternions (|‖q‖ − 1| > 1e-3),
/// too few motion samples, non-uniform motion rate.
ProcessedRecording ProcessRecording(const CsvTable& table, const RecordingDescription& desc);

/// Static info of the scene `recording` under which `bench analyze` runs a recording (the
/// scene itself, with the files' names and hashes as parameters, lives in analyze_command.cpp).
SceneInfo RecordingSceneInfo();

}  // namespace wb
