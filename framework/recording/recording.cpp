#include "framework/recording/recording.hpp"

#include <toml++/toml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "framework/core/error.hpp"
#include "framework/core/grasp.hpp"
#include "framework/recording/csv_table.hpp"
#include "framework/recording/savitzky_golay.hpp"

namespace wb {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kQuaternionNormTolerance = 1e-3;  // motion-capture quaternions are ~unit
constexpr double kUniformRateTolerance = 0.05;     // motion-capture period jitter allowed

// ---- grasp description (TOML) -------------------------------------------------------------

class DescriptionReader {
 public:
  DescriptionReader(std::string source, IssueCollector* issues)
      : source_(std::move(source)), issues_(issues) {}

  void Issue(const toml::node* node, const std::string& key, const std::string& message,
             const std::string& hint = {}) {
    int line = 0;
    int column = 0;
    if (node != nullptr) {
      line = static_cast<int>(node->source().begin.line);
      column = static_cast<int>(node->source().begin.column);
    }
    issues_->Add(InputIssue{source_, line, column, key, message, hint});
  }

  void RejectUnknown(const toml::table& table, const std::string& prefix,
                     std::initializer_list<const char*> known) {
    for (const auto& [k, v] : table) {
      bool found = false;
      for (const char* name : known) found = found || k.str() == name;
      if (!found) {
        const std::vector<std::string> names(known.begin(), known.end());
        Issue(&v, prefix + std::string(k.str()), "unknown key",
              UnknownNameHint(std::string(k.str()), names));
      }
    }
  }

  [[nodiscard]] bool Real(const toml::table& t, const char* key, const std::string& prefix, double* out) {
    const toml::node* n = t.get(key);
    if (n == nullptr) return false;
    if (auto d = n->value<double>();
        d && (n->is_floating_point() || n->is_integer()) && std::isfinite(*d)) {
      *out = *d;
      return true;
    }
    Issue(n, prefix + key, "expected a finite number");
    return false;
  }

  [[nodiscard]] bool Integer(const toml::table& t, const char* key, const std::string& prefix, int* out) {
    const toml::node* n = t.get(key);
    if (n == nullptr) return false;
    if (n->is_integer()) {
      *out = static_cast<int>(n->value<int64_t>().value_or(0));
      return true;
    }
    Issue(n, prefix + key, "expected an integer");
    return false;
  }

  [[nodiscard]] bool Flag(const toml::table& t, const char* key, const std::string& prefix, bool* out) {
    const toml::node* n = t.get(key);
    if (n == nullptr) return false;
    if (n->is_boolean()) {
      *out = n->value<bool>().value_or(false);
      return true;
    }
    Issue(n, prefix + key, "expected true or false");
    return false;
  }

  template <int N>
  [[nodiscard]] bool Vector(const toml::table& t, const char* key, const std::string& prefix,
              Eigen::Matrix<double, N, 1>* out) {
    const toml::node* n = t.get(key);
    if (n == nullptr) return false;
    const toml::array* a = n->as_array();
    if (a == nullptr || a->size() != static_cast<size_t>(N)) {
      Issue(n, prefix + key, "expected an array of " + std::to_string(N) + " numbers");
      return false;
    }
    for (int k = 0; k < N; ++k) {
      auto d = (*a)[static_cast<size_t>(k)].value<double>();
      if (!d || !std::isfinite(*d)) {
        Issue(n, prefix + key, "expected finite numbers");
        return false;
      }
      (*out)(k) = *d;
    }
    return true;
  }

 private:
  std::string source_;
  IssueCollector* issues_;
};

// ---- processing ---------------------------------------------------------------------------

struct Column6 {
  int idx[6];
};

double Median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

RecordingDescription ParseRecordingDescription(const std::string& text, const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(InputIssue{source,
                                static_cast<int>(e.source().begin.line),
                                static_cast<int>(e.source().begin.column),
                                {},
                                std::string(e.description()),
                                {}});
  }
  IssueCollector issues;
  DescriptionReader r(source, &issues);
  RecordingDescription d;
  d.source = source;
  r.RejectUnknown(root, "", {"object", "sensor", "motion", "processing"});

  if (const toml::table* object = root["object"].as_table()) {
    r.RejectUnknown(*object, "object.", {"mass_kg", "inertia_kg_m2"});
    // Optional keys: absent keeps the default, a bad value is already an issue.
    (void)r.Real(*object, "mass_kg", "object.", &d.object_mass_kg);
    if (const toml::node* n = object->get("inertia_kg_m2")) {
      Eigen::Matrix<double, 3, 1> diag;
      Eigen::Matrix<double, 9, 1> full;
      const toml::array* a = n->as_array();
      if (a != nullptr && a->size() == 3 &&
          r.Vector<3>(*object, "inertia_kg_m2", "object.", &diag)) {
        d.object_inertia = diag.asDiagonal();
      } else if (a != nullptr && a->size() == 9 &&
                 r.Vector<9>(*object, "inertia_kg_m2", "object.", &full)) {
        for (int k = 0; k < 9; ++k) d.object_inertia(k / 3, k % 3) = full(k);
      } else if (a == nullptr || (a->size() != 3 && a->size() != 9)) {
        r.Issue(n, "object.inertia_kg_m2", "expected 3 (diagonal) or 9 (row-major) numbers");
      }
    }
  }

  const toml::array* sensors = root["sensor"].as_array();
  if (sensors == nullptr || sensors->empty()) {
    r.Issue(root.get("sensor"), "sensor", "the description needs at least one [[sensor]]");
  } else {
    for (size_t k = 0; k < sensors->size(); ++k) {
      const std::string prefix = "sensor[" + std::to_string(k) + "].";
      const toml::table* s = (*sensors)[k].as_table();
      if (s == nullptr) {
        r.Issue(&(*sensors)[k], prefix, "expected a table");
        continue;
      }
      r.RejectUnknown(*s, prefix,
                      {"name", "position_m", "orientation_wxyz", "handle_mass_kg", "handle_com_m"});
      SensorMount m;
      if (auto name = (*s)["name"].value<std::string>()) {
        m.name = *name;
      } else {
        r.Issue(s, prefix + "name", "missing or not a string");
      }
      if (!r.Vector<3>(*s, "position_m", prefix, &m.position)) {
        if (s->get("position_m") == nullptr) r.Issue(s, prefix + "position_m", "missing");
      }
      Eigen::Matrix<double, 4, 1> q(1, 0, 0, 0);
      if (r.Vector<4>(*s, "orientation_wxyz", prefix, &q)) {
        if (std::abs(q.norm() - 1.0) > kQuaternionNormTolerance) {
          std::ostringstream msg;
          msg << "quaternion has norm " << q.norm() << ", expected 1 within "
              << kQuaternionNormTolerance;
          r.Issue(s->get("orientation_wxyz"), prefix + "orientation_wxyz", msg.str());
        }
      }
      m.rotation = Eigen::Quaterniond(q(0), q(1), q(2), q(3)).normalized().toRotationMatrix();
      // Optional keys: absent keeps the default, a bad value is already an issue.
      (void)r.Real(*s, "handle_mass_kg", prefix, &m.handle_mass_kg);
      m.handle_com = m.position;
      (void)r.Vector<3>(*s, "handle_com_m", prefix, &m.handle_com);
      if (m.handle_mass_kg < 0.0) r.Issue(s, prefix + "handle_mass_kg", "must be >= 0");
      for (const auto& other : d.sensors) {
        if (other.name == m.name)
          r.Issue(s, prefix + "name", "duplicate sensor name '" + m.name + "'");
      }
      d.sensors.push_back(m);
    }
  }

  if (const toml::table* motion = root["motion"].as_table()) {
    r.RejectUnknown(*motion, "motion.", {"filter", "window", "order"});
    if (auto f = (*motion)["filter"].value<std::string>(); f && *f != "savitzky_golay") {
      r.Issue(motion->get("filter"), "motion.filter", "unknown filter '" + *f + "'",
              "supported: savitzky_golay");
    }
    // Optional keys: absent keeps the default, a bad value is already an issue.
    (void)r.Integer(*motion, "window", "motion.", &d.filter_window);
    (void)r.Integer(*motion, "order", "motion.", &d.filter_order);
  }
  if (const toml::table* processing = root["processing"].as_table()) {
    r.RejectUnknown(*processing, "processing.", {"gravity_m_per_s2", "compensate_handles"});
    // Optional keys: absent keeps the default, a bad value is already an issue.
    (void)r.Vector<3>(*processing, "gravity_m_per_s2", "processing.", &d.gravity_world);
    (void)r.Flag(*processing, "compensate_handles", "processing.", &d.compensate_handles);
  }
  issues.ThrowIfAny();
  return d;
}

RecordingDescription ReadRecordingDescription(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(InputIssue{path, 0, 0, {}, "cannot open grasp description", {}});
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return ParseRecordingDescription(buffer.str(), path);
}

ProcessedRecording ProcessRecording(const CsvTable& table, const RecordingDescription& desc) {
  IssueCollector issues;
  const std::string& src = table.source();
  const auto& header = table.columns();
  // A missing column names what is expected and the header column nearest to it, if any.
  const auto require = [&](const std::string& name, const std::string& what) {
    const int idx = table.Find(name);
    if (idx < 0) {
      const std::string nearest = NearestName(name, header);
      issues.Add(InputIssue{src, 1, 0, name, "missing column (" + what + ")",
                            nearest.empty() ? "expected '" + name + "' in the header"
                                            : "found '" + nearest + "', expected '" + name + "'"});
    }
    return idx;
  };
  const int t_col = require("time_s", "time stamps");
  const char* suffix[6] = {"_fx_N", "_fy_N", "_fz_N", "_tx_Nm", "_ty_Nm", "_tz_Nm"};
  std::vector<Column6> wrench_cols;
  for (const auto& s : desc.sensors) {
    Column6 c{};
    for (int k = 0; k < 6; ++k) {
      c.idx[k] = require(s.name + suffix[k], "sensor '" + s.name + "' of " + desc.source);
    }
    wrench_cols.push_back(c);
  }
  // Wrench columns of a sensor the description does not name would be silently ignored.
  std::set<std::string> unnamed;
  std::string named;
  for (const auto& s : desc.sensors) named += (named.empty() ? "" : ", ") + s.name;
  for (const auto& column : header) {
    for (const char* end : suffix) {
      const std::string e(end);
      if (column.size() <= e.size() || column.compare(column.size() - e.size(), e.size(), e) != 0) {
        continue;
      }
      const std::string prefix = column.substr(0, column.size() - e.size());
      bool known = false;
      for (const auto& s : desc.sensors) known = known || s.name == prefix;
      if (!known && unnamed.insert(prefix).second) {
        issues.Add(InputIssue{src, 1, 0, column,
                              "wrench column of a sensor '" + prefix + "' that " + desc.source +
                                  " does not name (it names " + named + ")",
                              "add a [[sensor]] with name = \"" + prefix +
                                  "\" to the description, or remove the " + prefix + "_* columns"});
      }
    }
  }
  int pose_cols[7];
  const char* pose_names[7] = {"object_px_m", "object_py_m", "object_pz_m", "object_qw",
                               "object_qx",   "object_qy",   "object_qz"};
  for (int k = 0; k < 7; ++k) pose_cols[k] = require(pose_names[k], "object pose, motion capture");
  const int fi_col = table.Find("F_I_truth_N");
  const int ti_col = table.Find("T_I_truth_Nm");
  issues.ThrowIfAny();

  // Split rows into sensor rows and motion rows; check groups and time.
  const size_t rows = table.rows();
  std::vector<size_t> sensor_rows;
  std::vector<size_t> motion_rows;
  double last_time = -std::numeric_limits<double>::infinity();
  const auto add_issue = [&](size_t row, const std::string& key, const std::string& msg) {
    if (issues.issues().size() < 20) {
      issues.Add(InputIssue{src, static_cast<int>(table.line_of(row)), 0, key, msg, {}});
    }
  };
  for (size_t row = 0; row < rows; ++row) {
    if (!table.present(row, t_col)) {
      add_issue(row, "time_s", "missing time stamp");
      continue;
    }
    const double t = table.at(row, t_col);
    if (!(t > last_time)) add_issue(row, "time_s", "time is not strictly increasing");
    last_time = t;
    int sensor_cells = 0;
    int sensor_total = 0;
    int empty_col = -1;  // first empty and first filled sensor column of the row
    int filled_col = -1;
    std::string empty_sensor;
    for (std::size_t i = 0; i < wrench_cols.size(); ++i) {
      for (int k = 0; k < 6; ++k) {
        const int col = wrench_cols[i].idx[k];
        if (table.present(row, col)) {
          ++sensor_cells;
          if (filled_col < 0) filled_col = col;
        } else if (empty_col < 0) {
          empty_col = col;
          empty_sensor = desc.sensors[i].name;
        }
      }
      sensor_total += 6;
    }
    if (sensor_cells == sensor_total) {
      sensor_rows.push_back(row);
    } else if (sensor_cells != 0) {
      add_issue(row, header[static_cast<std::size_t>(empty_col)],
                "missing value of sensor '" + empty_sensor + "' while " +
                    header[static_cast<std::size_t>(filled_col)] +
                    " on the same row is filled (fill every sensor column of a row or none)");
    }
    int pose_cells = 0;
    int pose_empty = -1;
    int pose_filled = -1;
    for (int k = 0; k < 7; ++k) {
      if (table.present(row, pose_cols[k])) {
        ++pose_cells;
        if (pose_filled < 0) pose_filled = k;
      } else if (pose_empty < 0) {
        pose_empty = k;
      }
    }
    if (pose_cells == 7) {
      Eigen::Vector4d q(table.at(row, pose_cols[3]), table.at(row, pose_cols[4]),
                        table.at(row, pose_cols[5]), table.at(row, pose_cols[6]));
      if (std::abs(q.norm() - 1.0) > kQuaternionNormTolerance) {
        std::ostringstream msg;
        msg.precision(6);
        msg << "quaternion (object_qw, object_qx, object_qy, object_qz) has norm " << q.norm()
            << ", expected 1 within " << kQuaternionNormTolerance;
        add_issue(row, "object_qw…object_qz", msg.str());
      }
      motion_rows.push_back(row);
    } else if (pose_cells != 0) {
      add_issue(row, pose_names[pose_empty],
                std::string("missing motion-capture value while ") + pose_names[pose_filled] +
                    " on the same row is filled (fill all seven object_* columns of a row or "
                    "none)");
    }
  }
  if (motion_rows.size() < static_cast<size_t>(desc.filter_window)) {
    issues.Add(InputIssue{src,
                          0,
                          0,
                          {},
                          "only " + std::to_string(motion_rows.size()) +
                              " motion-capture rows; the filter needs at least " +
                              std::to_string(desc.filter_window),
                          {}});
  }
  if (sensor_rows.empty()) issues.Add(InputIssue{src, 0, 0, {}, "no complete sensor rows", {}});
  issues.ThrowIfAny();

  // Motion capture: uniform rate, continuous quaternion sign, Savitzky–Golay derivatives.
  const size_t m = motion_rows.size();
  std::vector<double> dts;
  for (size_t k = 1; k < m; ++k) {
    dts.push_back(table.at(motion_rows[k], t_col) - table.at(motion_rows[k - 1], t_col));
  }
  const double dt_motion = Median(dts);
  for (size_t k = 1; k < m; ++k) {
    if (std::abs(dts[k - 1] - dt_motion) > kUniformRateTolerance * dt_motion) {
      add_issue(motion_rows[k], "time_s",
                "motion-capture period " + std::to_string(dts[k - 1]) +
                    " s differs from the "
                    "median " +
                    std::to_string(dt_motion) + " s (dropped frames?)");
    }
  }
  issues.ThrowIfAny();
  Eigen::MatrixXd pose(static_cast<Eigen::Index>(m), 7);
  Eigen::Vector4d previous_q(1, 0, 0, 0);
  for (size_t k = 0; k < m; ++k) {
    for (int c = 0; c < 7; ++c)
      pose(static_cast<Eigen::Index>(k), c) = table.at(motion_rows[k], pose_cols[c]);
    Eigen::Vector4d q = pose.row(static_cast<Eigen::Index>(k)).tail<4>().transpose().normalized();
    if (k > 0 && q.dot(previous_q) < 0.0) q = -q;  // q and −q are one rotation
    pose.row(static_cast<Eigen::Index>(k)).tail<4>() = q.transpose();
    previous_q = q;
  }
  const SavitzkyGolay filter(desc.filter_window, desc.filter_order, dt_motion);
  Eigen::MatrixXd value, first, second;
  filter.Apply(pose, &value, &first, &second);

  // Per motion sample, in {o}: v_o, a_o, ω, g_o; then ω̇ by filtering ω.
  const auto mi = static_cast<Eigen::Index>(m);
  Eigen::MatrixXd motion_o(mi, 12);  // v(3) a(3) ω(3) g(3), all in {o}
  Eigen::MatrixXd omega(mi, 3);
  for (Eigen::Index k = 0; k < mi; ++k) {
    Eigen::Quaterniond q(value(k, 3), value(k, 4), value(k, 5), value(k, 6));
    const double norm = q.norm();
    q.coeffs() /= norm;
    const Eigen::Quaterniond q_dot(first(k, 3) / norm, first(k, 4) / norm, first(k, 5) / norm,
                                   first(k, 6) / norm);
    const Matrix3d R = q.toRotationMatrix();  // R_wo
    const Eigen::Quaterniond w = q.conjugate() * q_dot;
    const Vector3d w_o = 2.0 * w.vec();  // ω in {o}
    motion_o.block<1, 3>(k, 0) = (R.transpose() * first.block<1, 3>(k, 0).transpose()).transpose();
    motion_o.block<1, 3>(k, 3) = (R.transpose() * second.block<1, 3>(k, 0).transpose()).transpose();
    motion_o.block<1, 3>(k, 6) = w_o.transpose();
    motion_o.block<1, 3>(k, 9) = (R.transpose() * desc.gravity_world).transpose();
    omega.row(k) = w_o.transpose();
  }
  Eigen::MatrixXd omega_s, omega_dot, unused;
  filter.Apply(omega, &omega_s, &omega_dot, &unused);

  // Sensor samples with motion interpolated onto their time stamps.
  ProcessedRecording out;
  out.motion_rate_hz = 1.0 / dt_motion;
  std::vector<double> sensor_dts;
  for (size_t k = 1; k < sensor_rows.size(); ++k) {
    sensor_dts.push_back(table.at(sensor_rows[k], t_col) - table.at(sensor_rows[k - 1], t_col));
  }
  out.sensor_rate_hz = sensor_dts.empty() ? kNaN : 1.0 / Median(sensor_dts);
  const double t_first = table.at(motion_rows.front(), t_col);
  const double t_last = table.at(motion_rows.back(), t_col);
  const auto n = static_cast<Eigen::Index>(desc.sensors.size());
  double residual_sq = 0.0;
  size_t cursor = 0;
  out.samples.reserve(sensor_rows.size());
  for (size_t row : sensor_rows) {
    const double t = table.at(row, t_col);
    if (t < t_first || t > t_last) {
      ++out.dropped_rows;
      continue;
    }
    while (cursor + 1 < m && table.at(motion_rows[cursor + 1], t_col) < t) ++cursor;
    const size_t next = std::min(cursor + 1, m - 1);
    const double t0 = table.at(motion_rows[cursor], t_col);
    const double t1 = table.at(motion_rows[next], t_col);
    const double a = t1 > t0 ? (t - t0) / (t1 - t0) : 0.0;
    const auto c0 = static_cast<Eigen::Index>(cursor);
    const auto c1 = static_cast<Eigen::Index>(next);
    const Eigen::Matrix<double, 1, 12> mo = (1 - a) * motion_o.row(c0) + a * motion_o.row(c1);
    const Vector3d w_dot = ((1 - a) * omega_dot.row(c0) + a * omega_dot.row(c1)).transpose();
    const Vector3d v_o = mo.segment<3>(0).transpose();
    const Vector3d a_o = mo.segment<3>(3).transpose();
    const Vector3d w_o = mo.segment<3>(6).transpose();
    const Vector3d g_o = mo.segment<3>(9).transpose();

    Sample s;
    s.time_s = t;
    Problem& p = s.problem;
    p.Resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const SensorMount& mount = desc.sensors[static_cast<size_t>(i)];
      const Column6& c = wrench_cols[static_cast<size_t>(i)];
      const Vector3d f_s(table.at(row, c.idx[0]), table.at(row, c.idx[1]), table.at(row, c.idx[2]));
      const Vector3d t_s(table.at(row, c.idx[3]), table.at(row, c.idx[4]), table.at(row, c.idx[5]));
      p.r.col(i) = mount.position;
      Vector3d f = mount.rotation * f_s;
      Vector3d tq = mount.rotation * t_s;
      if (desc.compensate_handles && mount.handle_mass_kg > 0.0) {
        // Step 4: the handle moves with the object; its weight and inertial force reach the
        // object through the mount, at its centre of mass c_h.
        const Vector3d& c_h = mount.handle_com;
        const Vector3d a_h = a_o + w_dot.cross(c_h) + w_o.cross(w_o.cross(c_h));
        const Vector3d extra = mount.handle_mass_kg * (g_o - a_h);
        f += extra;
        tq += (c_h - mount.position).cross(extra);
      }
      p.h.col(i).head<3>() = f;
      p.h.col(i).tail<3>() = tq;
    }
    p.has_twist = true;
    p.linear_velocity = v_o;
    p.angular_velocity = w_o;
    if (fi_col >= 0 && table.present(row, fi_col)) s.F_I_truth = table.at(row, fi_col);
    if (ti_col >= 0 && table.present(row, ti_col)) s.T_I_truth = table.at(row, ti_col);
    if (desc.object_mass_kg > 0.0) {
      const Vector3d f_o = ObjectWrench(p.r, p.h).head<3>();
      residual_sq += (desc.object_mass_kg * (a_o - g_o) - f_o).squaredNorm();
    }
    out.samples.push_back(std::move(s));
  }
  out.newton_euler_residual_rms =
      desc.object_mass_kg > 0.0 && !out.samples.empty()
          ? std::sqrt(residual_sq / static_cast<double>(out.samples.size()))
          : kNaN;
  if (out.samples.empty()) {
    throw InputError(
        InputIssue{src, 0, 0, {}, "no sensor row lies within the motion-capture span", {}});
  }
  return out;
}

SceneInfo RecordingSceneInfo() {
  SceneInfo info;
  info.id = "recording";
  info.display_name = "Recorded sensor data";
  info.citation = "Donner2018 Sec. VI";
  info.summary = "force/torque sensors and motion capture, transformed into the object frame";
  info.truth = "truth columns of the recording where present, else none";
  return info;
}

}  // namespace wb
