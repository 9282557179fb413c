#include "framework/results/reader.hpp"

#include <cstdlib>
#include <nlohmann/json.hpp>

namespace wb {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// `s` as an SQL string literal.
std::string SqlQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += '\'';
    out += c;
  }
  return out + "'";
}

/// "1,2,3".
std::string IdList(const std::vector<long long>& ids) {
  std::string out;
  for (long long id : ids) out += (out.empty() ? "" : ",") + std::to_string(id);
  return out;
}

/// A number from a stored value (text that parses as one, too); NaN otherwise.
double ToReal(const DbValue& v) {
  if (const auto* d = std::get_if<double>(&v)) return *d;
  if (const auto* i = std::get_if<long long>(&v)) return static_cast<double>(*i);
  if (const auto* s = std::get_if<std::string>(&v)) {
    char* end = nullptr;
    const double x = std::strtod(s->c_str(), &end);
    if (end != s->c_str() && *end == '\0') return x;
  }
  return kNaN;
}

/// A stored value as table text ("" for NULL).
std::string ToText(const DbValue& v) { return FormatDbValue(v, ""); }

template <std::size_t N>
std::array<double, N> Reals(const std::vector<DbValue>& v, std::size_t first = 0) {
  std::array<double, N> out{};
  for (std::size_t k = 0; k < N; ++k) out[k] = ToReal(v[first + k]);
  return out;
}

/// True when `table` of the database has `column` (columns added late to schema version 2
/// are missing from files written before them).
bool HasColumn(ResultsDb& db, const std::string& table, const std::string& column) {
  bool found = false;
  db.Query(
      "SELECT 1 FROM pragma_table_info(" + SqlQuote(table) + ") WHERE name = " + SqlQuote(column),
      [&](const auto&, const std::vector<DbValue>&) { found = true; });
  return found;
}

// The columns that identify a cell apart from its code version.
constexpr const char* kIdentityColumns =
    "sr.scene, sr.scenario, sr.params_json, sr.seed, sr.repetition, mc.config_key, c.cost_s, "
    "c.cost_w, c.tolerance_abs_N, c.tolerance_abs_Nm, c.tolerance_rel, c.series_every";
constexpr std::size_t kIdentityCount = 12;

constexpr std::size_t kParamsJsonColumn = 2;  // sr.params_json in kIdentityColumns

/// `text` parsed and written again by nlohmann_json (compact, keys sorted), so that two spellings
/// of the same parameters (escapes, spacing) compare equal; `text` itself when it is not JSON.
std::string CanonicalJson(const std::string& text) {
  const nlohmann::json parsed = nlohmann::json::parse(text, nullptr, false);
  if (parsed.is_discarded()) return text;
  return parsed.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string Identity(const std::vector<DbValue>& v, std::size_t first) {
  std::string id;
  for (std::size_t k = first; k < first + kIdentityCount; ++k) {
    const std::string text = FormatDbValueExact(v[k]);
    id += (k - first == kParamsJsonColumn ? CanonicalJson(text) : text) + '\x1f';
  }
  return id;
}

}  // namespace

std::vector<ExperimentCellRow> ReadExperimentCells(ResultsDb& db, const std::string& experiment) {
  std::string sql =
      "SELECT ec.experiment, ec.entry, sr.scene, sr.scenario, ec.method_label, ec.run_label, "
      "ec.position, c.cell_id, sr.scene_run_id, sr.effectors, a.metric, a.value "
      "FROM experiment_cells ec "
      "JOIN cells c ON c.cell_key = ec.cell_key "
      "JOIN scene_runs sr ON sr.scene_run_id = c.scene_run_id "
      "JOIN aggregates a ON a.cell_id = c.cell_id";
  if (!experiment.empty()) sql += " WHERE ec.experiment = " + SqlQuote(experiment);
  sql += " ORDER BY ec.experiment, ec.position";
  std::vector<ExperimentCellRow> rows;
  std::map<std::pair<std::string, long long>, std::size_t> index;
  db.Query(sql, [&](const std::vector<std::string>&, const std::vector<DbValue>& v) {
    const auto key = std::make_pair(ToText(v[0]), std::get<long long>(v[6]));
    auto it = index.find(key);
    if (it == index.end()) {
      ExperimentCellRow row;
      row.experiment = ToText(v[0]);
      row.entry = ToText(v[1]);
      row.scene = ToText(v[2]);
      row.scenario = ToText(v[3]);
      row.method = ToText(v[4]);
      row.run = ToText(v[5]);
      row.position = std::get<long long>(v[6]);
      row.cell_id = std::get<long long>(v[7]);
      row.scene_run_id = std::get<long long>(v[8]);
      row.effectors = std::get<long long>(v[9]);
      it = index.emplace(key, rows.size()).first;
      rows.push_back(std::move(row));
    }
    rows[it->second].values[ToText(v[10])] = ToReal(v[11]);
  });
  return rows;
}

std::vector<std::string> ReadExperimentNames(ResultsDb& db) {
  std::vector<std::string> names;
  db.Query("SELECT DISTINCT experiment FROM experiment_cells ORDER BY experiment",
           [&](const auto&, const std::vector<DbValue>& v) { names.push_back(ToText(v[0])); });
  return names;
}

std::map<long long, std::map<std::string, std::string>> ReadRunParams(
    ResultsDb& db, const std::vector<long long>& runs) {
  std::map<long long, std::map<std::string, std::string>> params;
  db.Query("SELECT scene_run_id, name, value FROM scene_run_params WHERE scene_run_id IN (" +
               IdList(runs) + ")",
           [&](const auto&, const std::vector<DbValue>& v) {
             params[std::get<long long>(v[0])][ToText(v[1])] = ToText(v[2]);
           });
  return params;
}

std::string ReadNewestConfigToml(ResultsDb& db, const std::string& experiment) {
  std::string toml;
  db.Query("SELECT config_toml FROM experiments WHERE name = " + SqlQuote(experiment) +
               " ORDER BY started_at DESC, experiment_id DESC LIMIT 1",
           [&](const auto&, const std::vector<DbValue>& v) { toml = ToText(v[0]); });
  return toml;
}

std::vector<InvocationRow> ReadInvocations(ResultsDb& db, const std::string& experiment) {
  std::vector<InvocationRow> out;
  db.Query("SELECT * FROM experiments WHERE name = " + SqlQuote(experiment) +
               " ORDER BY started_at DESC, experiment_id DESC",
           [&](const std::vector<std::string>& columns, const std::vector<DbValue>& v) {
             InvocationRow inv;
             for (std::size_t k = 0; k < columns.size(); ++k) inv.fields[columns[k]] = ToText(v[k]);
             out.push_back(std::move(inv));
           });
  return out;
}

std::vector<std::string> ReadExperimentMethodIds(ResultsDb& db, const std::string& experiment) {
  std::vector<std::string> ids;
  db.Query(
      "SELECT mc.method FROM experiment_cells ec JOIN cells c ON c.cell_key = ec.cell_key "
      "JOIN method_configs mc ON mc.method_config_id = c.method_config_id WHERE "
      "ec.experiment = " +
          SqlQuote(experiment) + " ORDER BY ec.position",
      [&](const auto&, const std::vector<DbValue>& v) { ids.push_back(ToText(v[0])); });
  return ids;
}

std::vector<std::array<double, 4>> ReadCellSeries(ResultsDb& db, long long cell_id) {
  std::vector<std::array<double, 4>> rows;
  db.Query("SELECT time_s, F_I, T_I, gamma FROM series WHERE cell_id = " + std::to_string(cell_id) +
               " ORDER BY sample_index",
           [&](const auto&, const std::vector<DbValue>& v) { rows.push_back(Reals<4>(v)); });
  return rows;
}

std::vector<std::array<double, 9>> ReadRunSeries(ResultsDb& db, long long scene_run_id) {
  const bool pose = HasColumn(db, "run_series", "object_x");
  std::vector<std::array<double, 9>> rows;
  db.Query(std::string("SELECT time_s, F_I_truth, T_I_truth, F_I_reference, T_I_reference, ") +
               (pose ? "object_x, object_y, object_z, object_heading" : "NULL, NULL, NULL, NULL") +
               " FROM run_series WHERE scene_run_id = " + std::to_string(scene_run_id) +
               " ORDER BY sample_index",
           [&](const auto&, const std::vector<DbValue>& v) { rows.push_back(Reals<9>(v)); });
  return rows;
}

std::map<long long, std::vector<std::array<double, 12>>> ReadRunEffectorSeries(
    ResultsDb& db, long long scene_run_id) {
  const bool wrench = HasColumn(db, "run_series_effectors", "f_x");
  std::map<long long, std::vector<std::array<double, 12>>> rows;
  db.Query(std::string("SELECT e.effector, s.time_s, e.alpha_f, e.alpha_t, e.beta, e.beta_lin, "
                       "e.beta_rot, ") +
               (wrench ? "e.f_x, e.f_y, e.f_z, e.t_x, e.t_y, e.t_z"
                       : "NULL, NULL, NULL, NULL, NULL, NULL") +
               " FROM run_series_effectors e JOIN run_series s ON s.scene_run_id = "
               "e.scene_run_id AND s.sample_index = e.sample_index WHERE e.scene_run_id = " +
               std::to_string(scene_run_id) + " ORDER BY e.effector, e.sample_index",
           [&](const auto&, const std::vector<DbValue>& v) {
             rows[std::get<long long>(v[0])].push_back(Reals<12>(v, 1));
           });
  return rows;
}

std::vector<StoredSignal> ReadRunSignals(ResultsDb& db, long long scene_run_id) {
  std::vector<StoredSignal> signals;
  bool stored = false;  // the tables of schema version 3
  db.Query("SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'run_series_signals'",
           [&](const auto&, const std::vector<DbValue>&) { stored = true; });
  if (!stored) return signals;
  const std::string run = std::to_string(scene_run_id);
  db.Query("SELECT name, unit, description FROM run_signals WHERE scene_run_id = " + run +
               " ORDER BY position",
           [&](const auto&, const std::vector<DbValue>& v) {
             signals.push_back(StoredSignal{{ToText(v[0]), ToText(v[1]), ToText(v[2])}, {}});
           });
  for (auto& signal : signals) {
    db.Query(
        "SELECT r.time_s, v.value FROM run_series_signals v JOIN run_series r ON "
        "r.scene_run_id = v.scene_run_id AND r.sample_index = v.sample_index WHERE "
        "v.scene_run_id = " +
            run + " AND v.name = " + SqlQuote(signal.info.name) + " ORDER BY v.sample_index",
        [&](const auto&, const std::vector<DbValue>& v) {
          signal.points.emplace_back(ToReal(v[0]), ToReal(v[1]));
        });
  }
  return signals;
}

std::vector<TimingPoint> ReadTimingPoints(ResultsDb& db) {
  std::vector<TimingPoint> points;
  db.Query(
      "SELECT method, n, real_time_ns FROM timings WHERE aggregate IN ('', 'median') "
      "ORDER BY method, n",
      [&](const auto&, const std::vector<DbValue>& v) {
        points.push_back({ToText(v[0]), std::get<long long>(v[1]), ToReal(v[2])});
      });
  return points;
}

std::vector<MemberCellRow> ReadMembership(ResultsDb& db, const std::string& experiment) {
  std::vector<MemberCellRow> out;
  db.Query(std::string("SELECT ec.entry, sr.scenario, ec.run_label, ec.method_label, c.cell_id, "
                       "c.code_version, ") +
               kIdentityColumns +
               " FROM experiment_cells ec JOIN cells c ON c.cell_key = ec.cell_key"
               " JOIN scene_runs sr ON sr.scene_run_id = c.scene_run_id"
               " JOIN method_configs mc ON mc.method_config_id = c.method_config_id"
               " WHERE ec.experiment = " +
               SqlQuote(experiment) + " ORDER BY ec.position",
           [&](const auto&, const std::vector<DbValue>& v) {
             MemberCellRow m;
             m.entry = FormatDbValueExact(v[0]);
             m.scenario = FormatDbValueExact(v[1]);
             m.run_label = FormatDbValueExact(v[2]);
             m.method_label = FormatDbValueExact(v[3]);
             m.cell_id = std::get<long long>(v[4]);
             m.code_version = FormatDbValueExact(v[5]);
             m.identity = Identity(v, 6);
             out.push_back(std::move(m));
           });
  return out;
}

std::vector<CellVersionRow> ReadOkCells(ResultsDb& db) {
  std::vector<CellVersionRow> out;
  db.Query(std::string("SELECT c.cell_id, c.code_version, c.created_at, ") + kIdentityColumns +
               " FROM cells c JOIN scene_runs sr ON sr.scene_run_id = c.scene_run_id"
               " JOIN method_configs mc ON mc.method_config_id = c.method_config_id"
               " WHERE c.status = 'ok'",
           [&](const auto&, const std::vector<DbValue>& v) {
             out.push_back({std::get<long long>(v[0]), FormatDbValueExact(v[1]),
                            FormatDbValueExact(v[2]), Identity(v, 3)});
           });
  return out;
}

std::map<long long, std::map<std::string, double>> ReadAggregates(
    ResultsDb& db, const std::vector<long long>& cell_ids) {
  std::map<long long, std::map<std::string, double>> out;
  if (cell_ids.empty()) return out;
  db.Query(
      "SELECT cell_id, metric, value FROM aggregates WHERE cell_id IN (" + IdList(cell_ids) + ")",
      [&](const auto&, const std::vector<DbValue>& v) {
        out[std::get<long long>(v[0])][FormatDbValueExact(v[1])] = ToReal(v[2]);
      });
  return out;
}

std::vector<double> ReadOkSolveTimes(ResultsDb& db, long long cell_id) {
  std::vector<double> out;
  db.Query(
      "SELECT solve_ns FROM series WHERE status = 'ok' AND solve_ns IS NOT NULL AND "
      "cell_id = " +
          std::to_string(cell_id),
      [&](const auto&, const std::vector<DbValue>& v) { out.push_back(ToReal(v[0])); });
  return out;
}

std::map<std::pair<std::string, std::string>, double> ReadWallTimePerSample(ResultsDb& db) {
  std::map<std::pair<std::string, std::string>, double> out;
  db.Query(
      "SELECT mc.config_key, sr.scene, SUM(c.wall_ns), SUM(c.samples) FROM cells c "
      "JOIN method_configs mc ON mc.method_config_id = c.method_config_id "
      "JOIN scene_runs sr ON sr.scene_run_id = c.scene_run_id "
      "WHERE c.status = 'ok' AND c.samples > 0 GROUP BY mc.config_key, sr.scene",
      [&](const auto&, const std::vector<DbValue>& v) {
        const auto* key = std::get_if<std::string>(&v[0]);
        const auto* scene = std::get_if<std::string>(&v[1]);
        const auto* ns = std::get_if<long long>(&v[2]);
        const auto* samples = std::get_if<long long>(&v[3]);
        if (key && scene && ns && samples && *samples > 0) {
          out[{*key, *scene}] = static_cast<double>(*ns) / static_cast<double>(*samples);
        }
      });
  return out;
}

std::vector<InapplicableCellRow> ReadInapplicableCells(ResultsDb& db,
                                                       const std::string& experiment) {
  std::vector<InapplicableCellRow> out;
  db.Query(
      "SELECT ec.method_label, c.samples, (SELECT GROUP_CONCAT(DISTINCT f.message) FROM failures f "
      "WHERE f.cell_id = c.cell_id AND f.status = 'not_applicable') "
      "FROM experiment_cells ec JOIN cells c ON c.cell_key = ec.cell_key "
      "JOIN aggregates a ON a.cell_id = c.cell_id AND a.metric = 'not_applicable' "
      "WHERE ec.experiment = " +
          SqlQuote(experiment) +
          " AND c.samples > 0 AND a.value = c.samples "
          "ORDER BY ec.position",
      [&](const auto&, const std::vector<DbValue>& v) {
        InapplicableCellRow row;
        row.method_label = FormatDbValue(v[0]);
        row.samples = std::get<long long>(v[1]);
        if (const auto* why = std::get_if<std::string>(&v[2])) {
          row.reasons = *why;
          row.has_reasons = true;
        }
        out.push_back(std::move(row));
      });
  return out;
}

}  // namespace wb
