#include "framework/report/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "framework/core/error.hpp"
#include "framework/experiment/experiment.hpp"
#include "framework/report/html_report.hpp"
#include "framework/report/report_internal.hpp"
#include "framework/report/table_format.hpp"
#include "framework/scene.hpp"

namespace wb {
namespace report_detail {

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

/// Cells grouped by (experiment, scene entry, scenario), groups in order of first appearance.
/// Only cells of one entry belong together: two entries of the same scene differ in fixed
/// parameters (a sweep with no squeeze and a run with one, say) and are never averaged.
std::vector<std::vector<const CellRow*>> GroupCells(const std::vector<CellRow>& cells) {
  std::vector<std::vector<const CellRow*>> groups;
  std::map<std::string, std::size_t> index;
  for (const auto& c : cells) {
    const std::string key = c.experiment + '\x1f' + c.entry + '\x1f' + c.scenario;
    auto it = index.find(key);
    if (it == index.end()) {
      it = index.emplace(key, groups.size()).first;
      groups.emplace_back();
    }
    groups[it->second].push_back(&c);
  }
  return groups;
}

/// "beam" when the entry is named after its scene (or `beam#2`), else "sweep (scene beam)".
std::string EntryTitle(const std::string& entry, const std::string& scene) {
  if (entry == scene || entry.rfind(scene + "#", 0) == 0) return entry;
  return entry + " (scene " + scene + ")";
}

bool IsCount(const std::string& metric) {
  return metric == "samples" || metric == "failures" || metric == "not_applicable" ||
         metric == "iterations_max" || metric == "iterations_cold_max" ||
         metric == "iterations_warm_max" || metric == "runs";
}

double MeanFinite(const std::vector<double>& values) {
  double sum = 0.0;
  int count = 0;
  for (double v : values) {
    if (std::isfinite(v)) {
      sum += v;
      ++count;
    }
  }
  return count > 0 ? sum / count : kNaN;
}

}  // namespace report_detail

namespace {

using namespace report_detail;

/// The truth's value in a method column, or NaN.
double TruthValue(const CellRow& cell, const std::string& metric) {
  static const std::map<std::string, std::string> kTruthOf = {{"F_I_mean", "F_I_truth_mean"},
                                                              {"F_I_max", "F_I_truth_max"},
                                                              {"T_I_mean", "T_I_truth_mean"},
                                                              {"T_I_max", "T_I_truth_max"},
                                                              {"samples", "samples"}};
  const auto it = kTruthOf.find(metric);
  return it == kTruthOf.end() ? kNaN : cell.Value(it->second);
}

/// The scene's reference (not a truth: Sample::F_I_reference) in a method column, or NaN.
double ReferenceValue(const CellRow& cell, const std::string& metric) {
  static const std::map<std::string, std::string> kReferenceOf = {
      {"F_I_mean", "F_I_reference_mean"},
      {"F_I_max", "F_I_reference_max"},
      {"T_I_mean", "T_I_reference_mean"},
      {"T_I_max", "T_I_reference_max"},
  };
  const auto it = kReferenceOf.find(metric);
  return it == kReferenceOf.end() ? kNaN : cell.Value(it->second);
}

/// True when the cell's scene run carries a reference.
bool HasReference(const CellRow& cell) {
  return std::isfinite(cell.Value("F_I_reference_mean")) ||
         std::isfinite(cell.Value("T_I_reference_mean"));
}

// ---- noise floor ------------------------------------------------------------------------------

// Values below kNoiseFloorRelative × the applied wrench scale are shown as 0 in human formats.
// Double-precision round-off in a decomposition of wrenches of size W is about κ ε W (ε = 2.2e-16,
// κ the condition of the grasp): 1e-9 W lies above it for κ up to ~4e6, and far below any
// physically meaningful internal force. The experiment's [measures] tolerances (1e-3 N by
// default) are not used: they decide what counts as disagreement (false_disagreement_rate) and
// would hide real differences between methods, such as a solver's 1e-6 N convergence error.
constexpr double kNoiseFloorRelative = 1e-9;

/// The noise floor of a table row: kNoiseFloorRelative × the largest applied ½Σ‖f_i‖ (N) and
/// ½Σ‖t_o,i‖ (N m) over the row's runs (`applied_F_max`, `applied_T_max`), and
/// kNoiseFloorRelative itself for γ ∈ [0, 1].
struct NoiseFloor {
  double force_N = 0.0;
  double torque_Nm = 0.0;

  /// The floor of `metric` in its unit; 0 for metrics without one (counts, rates, ratios,
  /// times, J(h_M) whose unit is mixed).
  double For(const std::string& metric) const {
    if (metric == "gamma_mean") return kNoiseFloorRelative;
    if (metric.find("inflation") != std::string::npos) return 0.0;
    if (metric.rfind("plausibility_violation", 0) == 0) return std::max(force_N, torque_Nm);
    if (metric.rfind("F_I_", 0) == 0) return force_N;
    if (metric.rfind("T_I_", 0) == 0) return torque_Nm;
    return 0.0;
  }
};

NoiseFloor RunsNoiseFloor(const std::vector<const CellRow*>& cells) {
  NoiseFloor floor;
  for (const CellRow* c : cells) {
    const double f = c->Value("applied_F_max");
    const double t = c->Value("applied_T_max");
    if (std::isfinite(f)) floor.force_N = std::max(floor.force_N, kNoiseFloorRelative * f);
    if (std::isfinite(t)) floor.torque_Nm = std::max(floor.torque_Nm, kNoiseFloorRelative * t);
  }
  return floor;
}

// ---- numbers as text --------------------------------------------------------------------------

/// Human formats (table, markdown, html): 4 significant digits, counts as integers, values
/// below the noise floor as 0, NaN as "-".
std::string FormatHuman(const std::string& metric, double v, const NoiseFloor& floor) {
  if (!std::isfinite(v)) return "-";
  if (std::abs(v) < floor.For(metric)) return "0";
  char buf[32];
  if (IsCount(metric) && std::floor(v) == v) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
  } else {
    std::snprintf(buf, sizeof buf, "%.4g", v);
  }
  return buf;
}

/// A spread (standard deviation, interval half-width) in human formats: 2 significant digits,
/// below the noise floor as 0.
std::string FormatSpread(const std::string& metric, double v, const NoiseFloor& floor) {
  if (!std::isfinite(v)) return "";
  if (std::abs(v) < floor.For(metric)) return "0";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2g", v);
  // 190 rather than 1.9e+02: two significant digits without an exponent below 1e6.
  const double rounded = std::strtod(buf, nullptr);
  if (std::abs(rounded) >= 10.0 && std::abs(rounded) < 1e6) {
    std::snprintf(buf, sizeof buf, "%.0f", rounded);
  }
  return buf;
}

/// Machine formats (csv): the shortest text that reads back as the same double, NULL empty.
std::string FormatMachine(double v) { return FormatRealExact(v); }

/// "1.2e-08" with 2 significant digits, for captions.
std::string Short(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2g", v);
  return buf;
}

/// "3.8e-10 N", or "8e-09..3.8e-07 N" when the rows' floors differ (a table by run).
std::string FloorRange(const std::vector<double>& floors, const std::string& unit) {
  const auto [lo, hi] = std::minmax_element(floors.begin(), floors.end());
  const std::string low = Short(*lo);
  const std::string high = Short(*hi);
  return (low == high ? high : low + ".." + high) + " " + unit;
}

/// The caption stating the floors of the rows (`floors`), or "" when none of `metrics` has one.
std::string FloorCaption(const std::vector<NoiseFloor>& floors,
                         const std::vector<std::string>& metrics) {
  const NoiseFloor unit{1.0, 1.0};  // tells which metrics have a force or torque floor
  bool force = false, torque = false, gamma = false;
  for (const auto& m : metrics) {
    const bool plausibility = m.rfind("plausibility_violation", 0) == 0;
    gamma = gamma || m == "gamma_mean";
    force = force || plausibility || (m.rfind("F_I_", 0) == 0 && unit.For(m) > 0.0);
    torque = torque || plausibility || (m.rfind("T_I_", 0) == 0 && unit.For(m) > 0.0);
  }
  std::vector<double> force_N, torque_Nm;
  for (const auto& f : floors) {
    if (f.force_N > 0.0) force_N.push_back(f.force_N);
    if (f.torque_Nm > 0.0) torque_Nm.push_back(f.torque_Nm);
  }
  std::vector<std::string> parts;
  if (force && !force_N.empty()) parts.push_back(FloorRange(force_N, "N"));
  if (torque && !torque_Nm.empty()) parts.push_back(FloorRange(torque_Nm, "N m"));
  if (gamma) parts.push_back(Short(kNoiseFloorRelative) + " (gamma)");
  if (parts.empty()) return "";
  const bool per_run = std::any_of(parts.begin(), parts.end(),
                                   [](const std::string& p) { return p.find("..") != p.npos; });
  std::string text = std::string("0 = below noise floor 1e-9 x applied load") +
                     (per_run ? " (per run)" : "") + ": ";
  for (std::size_t k = 0; k < parts.size(); ++k) text += (k == 0 ? "" : ", ") + parts[k];
  return text;
}

// ---- tables -----------------------------------------------------------------------------------

/// A table row before formatting: the method (or "truth"), the run label or the run count,
/// and one value per metric.
struct TableRow {
  std::string method;
  std::string run;
  std::vector<double> values;
  NoiseFloor floor;        ///< of the row's runs
  std::string mark{};      ///< RowMark() of a row that is not a fair contest, else empty
  std::string relation{};  ///< RowKindName() of such a row (machine formats), else empty
  /// Per value, its spread over the row's replicate runs (n < 2: none); empty when the row is
  /// one run or a mean over runs that differ in more than seed and repetition.
  std::vector<Spread> spreads{};
};

/// The mark of a row kind in human tables.
const char* RowMark(RowKind kind) {
  switch (kind) {
    case RowKind::kTruthFormula:
      return "(=truth)";
    case RowKind::kTruthDefinition:
      return "(def)";
    case RowKind::kReferenceFormula:
      return "(=ref)";
  }
  return "";
}

/// One entry's comparison table: methods × metrics.
struct Table {
  std::string experiment, entry, scene, scenario;
  bool by_run = false;
  std::vector<std::string> metrics;
  std::vector<TableRow> rows;
  std::vector<std::string> notes;  ///< one line per mark used, printed below the table
  bool mixed_conditions = false;   ///< means over runs that differ in swept parameters

  std::string Title() const {
    return experiment + " / " + EntryTitle(entry, scene) +
           (scenario.empty() ? std::string() : " / " + scenario);
  }
  /// Column labels with units ("F_I mean [N]") for the human formats.
  std::vector<std::string> Header() const {
    std::vector<std::string> header = {"method", by_run ? "run" : "runs"};
    for (const auto& m : metrics) header.push_back(HeadingOf(m).Label());
    return header;
  }
  /// Column names as stored (metric names) for the machine formats.
  std::vector<std::string> MachineHeader() const {
    std::vector<std::string> header = {"method", by_run ? "run" : "runs"};
    header.insert(header.end(), metrics.begin(), metrics.end());
    return header;
  }
  /// True when some row carries a spread over replicates.
  bool HasSpreads() const {
    return std::any_of(rows.begin(), rows.end(),
                       [](const TableRow& r) { return !r.spreads.empty(); });
  }
  /// The table as text cells for the text, Markdown and LaTeX renderers.
  TextTable ToText() const {
    TextTable text;
    text.title = Title();
    const std::string caption = Caption();
    if (!caption.empty()) text.captions.push_back(caption);
    if (mixed_conditions) {
      text.captions.push_back(
          "means over runs with different parameter values (no spread): --by-run shows each run");
    }
    text.headings = {{"method", ""}, {by_run ? "run" : "runs", ""}};
    for (const auto& m : metrics) text.headings.push_back(HeadingOf(m));
    text.keys = MachineHeader();
    for (const auto& row : rows) {
      std::vector<TextCell> cells;
      for (auto& c : HumanCells(row)) cells.push_back({std::move(c), "", ""});
      for (std::size_t k = 0; k < row.spreads.size() && k < metrics.size(); ++k) {
        const Spread& s = row.spreads[k];
        if (s.n < 2 || !std::isfinite(s.sd)) continue;
        cells[k + 2].sd = FormatSpread(metrics[k], s.sd, row.floor);
        cells[k + 2].ci = FormatSpread(metrics[k], s.HalfWidth(), row.floor);
      }
      text.rows.push_back(std::move(cells));
    }
    text.notes = notes;
    return text;
  }
  /// A row's cells in a human format.
  std::vector<std::string> HumanCells(const TableRow& row) const {
    std::vector<std::string> cells = {row.mark.empty() ? row.method : row.method + ' ' + row.mark,
                                      row.run};
    for (std::size_t k = 0; k < metrics.size(); ++k) {
      cells.push_back(FormatHuman(metrics[k], row.values[k], row.floor));
    }
    return cells;
  }
  /// The noise floor stated above the table.
  std::string Caption() const {
    std::vector<NoiseFloor> floors;
    for (const auto& row : rows) floors.push_back(row.floor);
    return FloorCaption(floors, metrics);
  }
};

/// The mean over runs of each metric (counts add up over runs).
std::vector<double> CombineRuns(const std::vector<std::vector<double>>& per_run,
                                const std::vector<std::string>& metrics) {
  std::vector<double> out;
  for (std::size_t k = 0; k < metrics.size(); ++k) {
    std::vector<double> values;
    values.reserve(per_run.size());
    for (const auto& run : per_run) values.push_back(run[k]);
    double v = MeanFinite(values);
    if (IsCount(metrics[k]) && std::isfinite(v)) v *= static_cast<double>(values.size());
    out.push_back(v);
  }
  return out;
}

/// The spread of each metric over runs; none for counts (they add up over runs).
std::vector<Spread> RunSpreads(const std::vector<std::vector<double>>& per_run,
                               const std::vector<std::string>& metrics) {
  std::vector<Spread> out;
  for (std::size_t k = 0; k < metrics.size(); ++k) {
    std::vector<double> values;
    values.reserve(per_run.size());
    for (const auto& run : per_run) values.push_back(run[k]);
    out.push_back(IsCount(metrics[k]) ? Spread{} : SpreadOf(values));
  }
  return out;
}

/// True when the cells are two or more runs that differ only in seed and repetition (their run
/// labels agree after `seed=…` and `rep=…` are removed): their spread estimates the scatter of
/// one condition. Runs of a sweep differ in a parameter and get no spread.
bool AreReplicates(const std::vector<const CellRow*>& cells) {
  if (cells.size() < 2) return false;
  auto condition = [](const std::string& label) {
    std::string out;
    std::stringstream in(label);
    for (std::string part; std::getline(in, part, ',');) {
      if (part.rfind("seed=", 0) != 0 && part.rfind("rep=", 0) != 0) out += part + ',';
    }
    return out;
  };
  const std::string first = condition(cells.front()->run);
  return std::all_of(cells.begin(), cells.end(),
                     [&](const CellRow* c) { return condition(c->run) == first; });
}

std::vector<double> MethodValues(const CellRow& c, const std::vector<std::string>& metrics) {
  std::vector<double> values;
  values.reserve(metrics.size());
  for (const auto& m : metrics) values.push_back(c.Value(m));
  return values;
}

std::vector<double> TruthValues(const CellRow& c, const std::vector<std::string>& metrics) {
  std::vector<double> values;
  values.reserve(metrics.size());
  for (const auto& m : metrics) values.push_back(TruthValue(c, m));
  return values;
}

std::vector<double> ReferenceValues(const CellRow& c, const std::vector<std::string>& metrics) {
  std::vector<double> values;
  values.reserve(metrics.size());
  for (const auto& m : metrics) values.push_back(ReferenceValue(c, m));
  return values;
}

/// One row per (method, run), then the truth of each run (from the run's first cell) and its
/// reference where the scene has one; each with the floor of its run.
void AddRunRows(const std::vector<const CellRow*>& group, Table* t) {
  for (const CellRow* c : group) {
    t->rows.push_back({c->method, c->run, MethodValues(*c, t->metrics), RunsNoiseFloor({c})});
  }
  std::set<std::string> seen;
  for (const CellRow* c : group) {
    if (seen.insert(c->run).second) {
      t->rows.push_back({"truth", c->run, TruthValues(*c, t->metrics), RunsNoiseFloor({c})});
      if (HasReference(*c)) {
        t->rows.push_back(
            {"reference", c->run, ReferenceValues(*c, t->metrics), RunsNoiseFloor({c})});
      }
    }
  }
}

/// One row per method with the mean over the entry's runs, then the truth's mean.
void AddMeanRows(const std::vector<const CellRow*>& group, Table* t) {
  std::vector<std::string> order;
  std::map<std::string, std::vector<const CellRow*>> by_method;
  for (const CellRow* c : group) {
    if (by_method.count(c->method) == 0) order.push_back(c->method);
    by_method[c->method].push_back(c);
  }
  // A mean over runs is compared with the floor of the largest of them.
  const NoiseFloor floor = RunsNoiseFloor(group);
  for (const auto& method : order) {
    std::vector<std::vector<double>> per_run;
    for (const CellRow* c : by_method[method]) per_run.push_back(MethodValues(*c, t->metrics));
    t->rows.push_back(
        {method, std::to_string(per_run.size()), CombineRuns(per_run, t->metrics), floor});
    if (AreReplicates(by_method[method])) t->rows.back().spreads = RunSpreads(per_run, t->metrics);
  }
  std::vector<std::vector<double>> truth, reference;
  for (const CellRow* c : by_method[order.front()]) {
    truth.push_back(TruthValues(*c, t->metrics));
    if (HasReference(*c)) reference.push_back(ReferenceValues(*c, t->metrics));
  }
  const bool replicates = AreReplicates(by_method[order.front()]);
  t->mixed_conditions = !replicates && by_method[order.front()].size() > 1;
  t->rows.push_back({"truth", std::to_string(truth.size()), CombineRuns(truth, t->metrics), floor});
  if (replicates) t->rows.back().spreads = RunSpreads(truth, t->metrics);
  if (!reference.empty()) {
    t->rows.push_back(
        {"reference", std::to_string(reference.size()), CombineRuns(reference, t->metrics), floor});
    if (replicates) t->rows.back().spreads = RunSpreads(reference, t->metrics);
  }
}

Table BuildTable(const std::vector<const CellRow*>& group, const std::vector<std::string>& metrics,
                 bool by_run) {
  Table t;
  t.experiment = group.front()->experiment;
  t.entry = group.front()->entry;
  t.scene = group.front()->scene;
  t.scenario = group.front()->scenario;
  t.by_run = by_run;
  t.metrics = metrics;
  if (by_run) {
    AddRunRows(group, &t);
  } else {
    AddMeanRows(group, &t);
  }
  return t;
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

/// CSV: one line per row with the table's identity in front, the metrics under their stored
/// names; a table with a spread over replicates adds METRIC_sd, METRIC_ci95_low and
/// METRIC_ci95_high after the metrics (empty where a row has none). A header line whenever the
/// columns change (the first table, or a table whose layout differs from the one before).
void PrintCsv(const std::vector<Table>& tables, std::ostream& out) {
  std::vector<std::string> last_header;
  for (const auto& t : tables) {
    std::vector<std::string> header = t.MachineHeader();
    const bool spreads = t.HasSpreads();
    if (spreads) {
      for (const auto& m : t.metrics) {
        for (const char* suffix : {"_sd", "_ci95_low", "_ci95_high"}) header.push_back(m + suffix);
      }
    }
    if (header != last_header) {
      out << "experiment,scene,entry,scenario";
      for (const auto& h : header) out << ',' << CsvField(h);
      out << ",relation\n";
      last_header = header;
    }
    for (const auto& row : t.rows) {
      out << CsvField(t.experiment) << ',' << CsvField(t.scene) << ',' << CsvField(t.entry) << ','
          << CsvField(t.scenario) << ',' << CsvField(row.method) << ',' << CsvField(row.run);
      for (double v : row.values) out << ',' << FormatMachine(v);
      if (spreads) {
        for (std::size_t k = 0; k < t.metrics.size(); ++k) {
          const Spread s = k < row.spreads.size() ? row.spreads[k] : Spread{};
          const bool has = s.n >= 2 && std::isfinite(s.sd);
          for (double v : {s.sd, s.ci_low, s.ci_high}) out << ',' << (has ? FormatMachine(v) : "");
        }
      }
      out << ',' << CsvField(row.relation) << '\n';
    }
  }
}

void PrintTables(const std::vector<Table>& tables, const std::string& format,
                 const TextLayout& layout, std::ostream& out) {
  if (format == "csv") return PrintCsv(tables, out);
  if (format == "latex" && !tables.empty()) {
    out << "% WrenchBench report: LaTeX tables, \\usepackage{booktabs} in the preamble\n";
  }
  bool first = true;
  for (const auto& t : tables) {
    if (format == "markdown") {
      PrintMarkdownTable(t.ToText(), layout, first, out);
    } else if (format == "latex") {
      PrintLatexTable(t.ToText(), layout, out);
    } else {
      PrintTextTable(t.ToText(), layout, first, out);
    }
    first = false;
  }
}

/// The tables as the human formats show them, for the HTML page.
std::vector<TableText> TableTexts(const std::vector<Table>& tables) {
  std::vector<TableText> texts;
  for (const auto& t : tables) {
    TableText text{t.experiment, t.entry,    t.scene, t.scenario, t.Title(),
                   t.Caption(),  t.Header(), {},      t.notes};
    for (const auto& row : t.rows) text.rows.push_back(t.HumanCells(row));
    texts.push_back(std::move(text));
  }
  return texts;
}

/// `report.by_run` of the newest stored definition of `experiment` (its effective TOML in
/// `experiments.config_toml`); false when none is stored or it cannot be read.
bool StoredByRun(ResultsDb& db, const std::string& experiment) {
  const std::string toml = ReadNewestConfigToml(db, experiment);
  if (toml.empty()) return false;
  try {
    return ParseExperiment(toml, "experiments.config_toml of '" + experiment + "'", {})
        .report.by_run;
  } catch (const InputError&) {
    return false;  // a definition this build cannot read: the default layout
  }
}

}  // namespace

const std::vector<std::string>& DefaultReportMetrics() {
  // failures before the solve time: when a narrow terminal leaves a column out, it is the last.
  static const std::vector<std::string> metrics = {
      "F_I_mean", "T_I_mean", "gamma_mean", "F_I_rmse", "T_I_rmse", "failures", "solve_ns_median"};
  return metrics;
}

const std::vector<std::string>& WideReportMetrics() {
  static const std::vector<std::string> metrics = {"F_I_mean",
                                                   "F_I_max",
                                                   "T_I_mean",
                                                   "T_I_max",
                                                   "gamma_mean",
                                                   "F_I_rmse",
                                                   "T_I_rmse",
                                                   "false_disagreement_rate",
                                                   "plausibility_violation_max",
                                                   "solve_ns_median",
                                                   "solve_ns_p95",
                                                   "failures"};
  return metrics;
}

namespace {

/// Marks the rows whose method is not a fair contest in this scene and scenario (the scene
/// catalogue's RowRelation; a relation with a parameter condition marks a row only when every
/// run in it satisfies it), with one note per (kind, reason), and states the reference's source.
void MarkRelations(const SceneCatalog& scenes, const std::vector<const CellRow*>& group,
                   const RunParams& params, Table* t) {
  const SceneEntry* entry = FindScene(scenes, t->scene);
  if (entry == nullptr) return;
  auto relation_of = [&](const TableRow& row) -> const RowRelation* {
    const RowRelation* found = nullptr;
    for (const CellRow* c : group) {
      if (c->method != row.method || (t->by_run && c->run != row.run)) continue;
      const auto p = params.find(c->scene_run_id);
      const RowRelation* r = FindRowRelation(entry->info, t->scenario, row.method,
                                             p == params.end() ? nullptr : &p->second);
      if (r == nullptr || (found != nullptr && r != found)) return nullptr;
      found = r;
    }
    return found;
  };
  // One note per (kind, reason), naming every method it marks: "opt, beam2d (def) ...".
  std::vector<std::pair<const RowRelation*, std::vector<std::string>>> notes;
  for (auto& row : t->rows) {
    const RowRelation* r = relation_of(row);
    if (r == nullptr) continue;
    row.mark = RowMark(r->kind);
    row.relation = RowKindName(r->kind);
    auto it = std::find_if(notes.begin(), notes.end(), [&](const auto& n) {
      return n.first->kind == r->kind && n.first->reason == r->reason;
    });
    if (it == notes.end()) it = notes.insert(notes.end(), {r, {}});
    if (std::find(it->second.begin(), it->second.end(), row.method) == it->second.end()) {
      it->second.push_back(row.method);
    }
  }
  for (const auto& [r, methods] : notes) {
    std::string names;
    for (const auto& m : methods) names += (names.empty() ? "" : ", ") + m;
    std::string note = names + ' ' + RowMark(r->kind) + ' ' + RowKindName(r->kind);
    if (!r->param.empty()) note += " (" + r->param + " = " + r->value + ")";
    t->notes.push_back(note + ": " + r->reason);
  }
  for (const auto& row : t->rows) {
    if (row.method == "reference" && !entry->info.reference.empty()) {
      t->notes.push_back("reference (not a truth): " + entry->info.reference);
      break;
    }
  }
}

/// "a, b, c" of the distinct `values`, in order.
std::string JoinDistinct(const std::vector<std::string>& values) {
  std::set<std::string> seen;
  std::string out;
  for (const auto& v : values) {
    if (seen.insert(v).second) out += (out.empty() ? "" : ", ") + (v.empty() ? "\"\"" : v);
  }
  return out;
}

/// True when run label `label` is `filter` or has every `key=value` part of `filter`.
bool RunMatches(const std::string& label, const std::string& filter) {
  if (label == filter) return true;
  std::set<std::string> parts;
  std::stringstream in(label);
  for (std::string part; std::getline(in, part, ',');) parts.insert(part);
  std::stringstream want(filter);
  bool any = false;
  for (std::string part; std::getline(want, part, ',');) {
    if (part.empty()) continue;
    if (parts.count(part) == 0) return false;
    any = true;
  }
  return any;
}

/// True when method label `label` is one of `filters`, or its id (before `[`) is.
bool MethodMatches(const std::string& label, const std::vector<std::string>& filters) {
  const std::string id = label.substr(0, label.find('['));
  return std::any_of(filters.begin(), filters.end(),
                     [&](const std::string& f) { return f == label || f == id; });
}

/// Keeps the cells that pass the scenario, method and run filters; throws InputError naming the
/// filter that leaves nothing, with the values it could have matched.
std::vector<CellRow> FilterCells(std::vector<CellRow> cells, const ReportOptions& options) {
  auto apply = [&](const std::string& option, const std::string& value, bool active, auto&& keep,
                   auto&& name) {
    if (!active) return;
    std::vector<std::string> known;
    std::vector<CellRow> kept;
    for (auto& c : cells) {
      known.push_back(name(c));
      if (keep(c)) kept.push_back(std::move(c));
    }
    if (kept.empty()) {
      throw InputError("no results match " + option + " " + value, option,
                       "the selected results have: " + JoinDistinct(known));
    }
    cells = std::move(kept);
  };
  auto list = [](const std::vector<std::string>& v) {
    std::string out;
    for (const auto& s : v) out += (out.empty() ? "" : ",") + s;
    return out;
  };
  apply(
      "--scenario", list(options.scenarios), !options.scenarios.empty(),
      [&](const CellRow& c) {
        return std::find(options.scenarios.begin(), options.scenarios.end(), c.scenario) !=
               options.scenarios.end();
      },
      [](const CellRow& c) { return c.scenario; });
  apply(
      "--method", list(options.methods), !options.methods.empty(),
      [&](const CellRow& c) { return MethodMatches(c.method, options.methods); },
      [](const CellRow& c) { return c.method; });
  apply(
      "--run", options.run, !options.run.empty(),
      [&](const CellRow& c) { return RunMatches(c.run, options.run); },
      [](const CellRow& c) { return c.run; });
  return cells;
}

}  // namespace

void WriteReport(ResultsDb& db, const ReportOptions& options, std::ostream& out) {
  const std::set<std::string> formats = {"table", "markdown", "csv", "latex", "html"};
  if (formats.count(options.format) == 0) {
    throw InputError("unknown report format '" + options.format + "'", "--format",
                     "table, markdown, csv, latex or html");
  }
  std::vector<CellRow> cells = ReadExperimentCells(db, options.experiment);
  if (cells.empty()) {
    const std::vector<std::string> names = ReadExperimentNames(db);
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    throw InputError(options.experiment.empty()
                         ? std::string("the database holds no results")
                         : "no results for experiment '" + options.experiment + "'",
                     "--experiment",
                     known.empty() ? "run `bench run FILE.toml` first" : "experiments: " + known);
  }
  cells = FilterCells(std::move(cells), options);
  const std::vector<std::string>& metrics =
      !options.metrics.empty() ? options.metrics
                               : (options.wide ? WideReportMetrics() : DefaultReportMetrics());
  {
    std::set<std::string> known;
    for (const auto& c : cells) {
      for (const auto& [m, v] : c.values) known.insert(m);
    }
    for (const auto& m : metrics) {
      if (known.count(m) == 0) {
        std::string list;
        for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
        throw InputError("unknown metric '" + m + "'", "--metrics", "known: " + list);
      }
    }
  }

  RunParams run_params;  // scene parameters of every run, for conditional row relations
  if (options.scenes != nullptr) {
    std::vector<long long> runs;
    runs.reserve(cells.size());
    for (const auto& c : cells) runs.push_back(c.scene_run_id);
    run_params = ReadRunParams(db, runs);
  }
  std::map<std::string, bool> by_run;  // experiment → one row per run
  std::vector<Table> tables;
  for (const auto& group : GroupCells(cells)) {
    const std::string& experiment = group.front()->experiment;
    if (by_run.count(experiment) == 0) {
      by_run[experiment] =
          options.by_run.has_value() ? *options.by_run : StoredByRun(db, experiment);
    }
    tables.push_back(BuildTable(group, metrics, by_run[experiment]));
    if (options.scenes != nullptr)
      MarkRelations(*options.scenes, group, run_params, &tables.back());
  }
  if (options.format == "html") return WriteHtmlPage(db, options, TableTexts(tables), out);
  TextLayout layout;
  layout.width = options.wide ? 0 : options.width;
  layout.spread = options.spread;
  PrintTables(tables, options.format, layout, out);
}

}  // namespace wb
