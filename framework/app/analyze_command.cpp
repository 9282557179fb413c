/// \file
/// `bench analyze RECORDING.csv --grasp DESCRIPTION.toml`: every method and measure on recorded
/// sensor data (Donner2018 Sec. VI), into the same database and reports as simulated
/// runs. The recording becomes the scene `recording` of a one-run experiment whose parameters
/// carry the recording's and the description's file names and SHA-256 hashes, so a changed
/// file is a new cell and an unchanged one is not recomputed.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "framework/app/cli.hpp"
#include "framework/catalog.hpp"
#include "framework/core/error.hpp"
#include "framework/experiment/experiment.hpp"
#include "framework/experiment/hash.hpp"
#include "framework/recording/csv_table.hpp"
#include "framework/recording/recording.hpp"
#include "framework/report/report.hpp"
#include "framework/results/reader.hpp"
#include "framework/runner/runner.hpp"

namespace wb {
namespace {

struct AnalyzeOptions {
  std::string recording;
  std::string grasp;
  std::vector<std::string> methods{"pm", "pinv", "nonsqueezing", "virtual_linkage", "opt"};
  std::string name;
  std::string db = "results/results.db";
  std::vector<std::string> sets;
  int jobs = 0;
  bool force = false;
  std::string format = "table";
  std::string progress = "auto";
};

std::string ReadFile(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(InputIssue{path, 0, 0, {}, "cannot open " + what, {}});
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string TomlString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

/// The parameters of the `recording` scene: identity of the inputs (for the cell key and the
/// experiment record) plus the duration and period for progress.
struct RecordingParams {
  std::string file;
  std::string file_sha256;
  std::string grasp;
  std::string grasp_sha256;
  double duration_s = 0.0;
  double dt_s = 0.001;
  void Visit(ParamVisitor& v) {
    v.Text("file", &file, "recording CSV");
    v.Text("file_sha256", &file_sha256, "SHA-256 of the recording");
    v.Text("grasp", &grasp, "grasp description TOML");
    v.Text("grasp_sha256", &grasp_sha256, "SHA-256 of the grasp description");
    v.Real("duration_s", &duration_s, "recording duration", "s", 0.0, 1e12);
    v.Real("dt_s", &dt_s, "median sensor period", "s", 0.0, 1e12);
  }
};

/// The scene `recording`: replays a processed recording; its parameters (files, hashes) are
/// what the runner records and keys the cells by.
class AnalyzedRecordingScene final : public Scene {
 public:
  AnalyzedRecordingScene(std::shared_ptr<const ProcessedRecording> recording,
                         RecordingParams params)
      : Scene(RecordingSceneInfo()), recording_(std::move(recording)), params_(std::move(params)) {}
  std::string scenario() const override {
    return std::filesystem::path(params_.file).filename().string();
  }
  void VisitParams(ParamVisitor& v) override { params_.Visit(v); }
  std::int64_t ExpectedSamples() const override {
    return static_cast<std::int64_t>(recording_->samples.size());
  }
  std::int64_t Record(std::uint64_t, const SampleSink& sink) override {
    std::int64_t count = 0;
    for (const auto& s : recording_->samples) {
      ++count;
      if (!sink(s)) break;
    }
    return count;
  }

 private:
  std::shared_ptr<const ProcessedRecording> recording_;
  RecordingParams params_;
};

/// The recording processed against its grasp description, with a one-paragraph summary on
/// stderr; `params` gets the file names, digests, duration and time step that key its cells.
std::shared_ptr<const ProcessedRecording> LoadRecording(const AnalyzeOptions& opt,
                                                        RecordingParams* params) {
  const std::string csv_text = ReadFile(opt.recording, "recording");
  const std::string grasp_text = ReadFile(opt.grasp, "grasp description");
  const RecordingDescription description = ParseRecordingDescription(grasp_text, opt.grasp);
  auto recording = std::make_shared<const ProcessedRecording>(
      ProcessRecording(CsvTable::Parse(csv_text, opt.recording), description));
  std::cerr << "recording " << opt.recording << ": " << recording->samples.size();
  if (std::isfinite(recording->sensor_rate_hz)) {
    std::cerr << " samples at " << recording->sensor_rate_hz << " Hz";
  } else {
    // One sensor row: no sensor period to take the median of.
    std::cerr << " sample (a single sensor row, so no sensor rate)";
  }
  std::cerr << ", motion capture at " << recording->motion_rate_hz << " Hz";
  if (recording->dropped_rows > 0) {
    std::cerr << ", " << recording->dropped_rows
              << " sensor rows outside the motion-capture span dropped";
  }
  std::cerr << '\n';
  if (std::isfinite(recording->newton_euler_residual_rms)) {
    std::cerr << "Newton-Euler residual |m (a - g) - f_o| (RMS): "
              << recording->newton_euler_residual_rms << " N\n";
  }
  params->file = opt.recording;
  params->file_sha256 = Sha256Hex(csv_text);
  params->grasp = opt.grasp;
  params->grasp_sha256 = Sha256Hex(grasp_text);
  params->duration_s = recording->samples.back().time_s - recording->samples.front().time_s;
  params->dt_s = recording->sensor_rate_hz > 0 ? 1.0 / recording->sensor_rate_hz : 0.001;
  return recording;
}

/// The experiment, written as the TOML that `bench run` would read, so that it is validated
/// and recorded the same way (with `--set` applied).
ExperimentSpec AnalyzeExperiment(const AnalyzeOptions& opt, const RecordingParams& params) {
  const std::string name = opt.name.empty()
                               ? "analyze-" + std::filesystem::path(opt.recording).stem().string()
                               : opt.name;
  std::ostringstream toml;
  toml.precision(17);
  toml << "name = " << TomlString(name) << "\n"
       << "description = " << TomlString("bench analyze " + opt.recording) << "\n"
       << "database = " << TomlString(opt.db) << "\n";
  // One table per method, so `--set methods.<id>.params.<key>=…` can reach its parameters.
  for (const auto& id : opt.methods) toml << "\n[[methods]]\nid = " << TomlString(id) << "\n";
  toml << "\n[[scenes]]\nid = \"recording\"\n[scenes.params]\n"
       << "file = " << TomlString(params.file)
       << "\nfile_sha256 = " << TomlString(params.file_sha256)
       << "\ngrasp = " << TomlString(params.grasp)
       << "\ngrasp_sha256 = " << TomlString(params.grasp_sha256)
       << "\nduration_s = " << params.duration_s << "\ndt_s = " << params.dt_s << "\n";
  return ParseExperiment(toml.str(), "bench analyze", opt.sets);
}

/// The built-in scenes plus `recording` as the scene that replays it.
SceneCatalog ScenesWithRecording(std::shared_ptr<const ProcessedRecording> recording) {
  SceneCatalog scenes = BuiltinScenes();
  SceneEntry entry;
  entry.info = RecordingSceneInfo();
  entry.describe = [] {
    RecordingParams p;
    return DescribeParams([&p](ParamVisitor& v) { p.Visit(v); });
  };
  entry.create = [recording = std::move(recording)](const ParamValues& values,
                                                    const std::string& key_prefix) {
    RecordingParams p;
    IssueCollector issues;
    ApplyParamValues(values, key_prefix, &issues, [&p](ParamVisitor& v) { p.Visit(v); });
    issues.ThrowIfAny();
    return std::unique_ptr<Scene>(std::make_unique<AnalyzedRecordingScene>(recording, p));
  };
  scenes.push_back(entry);
  return scenes;
}

/// Says, for each method for which no sample was applicable, that it produced nothing to
/// analyse and why; returns how many there are.
int ReportInapplicableMethods(ResultsDb& db, const std::string& experiment) {
  int inapplicable = 0;
  for (const InapplicableCellRow& cell : ReadInapplicableCells(db, experiment)) {
    ++inapplicable;
    std::cerr << "error: " << cell.method_label << ": every one of the " << cell.samples
              << " samples is not_applicable";
    if (cell.has_reasons) std::cerr << " (" << cell.reasons << ")";
    std::cerr << '\n';
  }
  return inapplicable;
}

int RunAnalyze(const AnalyzeOptions& opt) {
  RecordingParams params;
  auto recording = LoadRecording(opt, &params);
  const ExperimentSpec spec = AnalyzeExperiment(opt, params);
  const SceneCatalog scenes = ScenesWithRecording(std::move(recording));

  const BuildInfo build = CurrentBuildInfo();
  const ExperimentPlan plan = PlanExperiment(spec, BuiltinMethods(), scenes, build.code_version());
  RunOptions options;
  options.jobs = opt.jobs;
  options.force = opt.force;
  options.build = build;
  options.progress = opt.progress == "lines"  ? ProgressStyle::kLines
                     : opt.progress == "none" ? ProgressStyle::kNone
                                              : ProgressStyle::kAuto;
  options.command_line = "bench analyze " + opt.recording + " --grasp " + opt.grasp;
  const RunResult result = RunExperiment(plan, BuiltinMethods(), scenes, spec.database, options);
  std::cerr << "computed " << result.outcome.cells_computed << " cells, "
            << result.outcome.cells_skipped << " already stored -> " << spec.database << '\n';
  ResultsDb db(spec.database, ResultsDb::Mode::kReadOnly);
  if (opt.format != "none") {
    ReportOptions report;
    report.scenes = &scenes;
    report.experiment = spec.name;
    report.format = opt.format;
    WriteReport(db, report, std::cout);
  }
  const int inapplicable = ReportInapplicableMethods(db, spec.name);
  return result.outcome.cells_failed > 0 || inapplicable > 0 ? 1 : 0;
}

}  // namespace

void AddAnalyzeCommand(CLI::App& app, CliState& state) {
  auto* cmd = app.add_subcommand("analyze", "Run the methods and measures on recorded sensor data");
  auto opt = std::make_shared<AnalyzeOptions>();
  cmd->add_option("recording", opt->recording, "recording CSV (see experiments/data/README.md)")
      ->required();
  cmd->add_option("--grasp,-g", opt->grasp, "grasp description TOML")->required();
  cmd->add_option("--methods,-m", opt->methods, "method ids")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--name", opt->name, "experiment name (default: analyze-<file stem>)");
  cmd->add_option("--db", opt->db, "results database")->capture_default_str();
  cmd->add_option("--set", opt->sets, "override a key of the generated experiment (as bench run)");
  cmd->add_option("--jobs,-j", opt->jobs, "worker threads (default: number of cores)");
  cmd->add_flag("--force", opt->force, "recompute stored cells");
  cmd->add_option("--format", opt->format, "final table format")
      ->check(CLI::IsMember({"table", "markdown", "csv", "html", "none"}))
      ->capture_default_str();
  cmd->add_option("--progress", opt->progress, "progress display")
      ->check(CLI::IsMember({"auto", "lines", "none"}));
  cmd->callback([opt, &state] { state.exit_code = RunAnalyze(*opt); });
}

}  // namespace wb
