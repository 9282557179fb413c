#include "framework/runner/runner.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include "framework/core/error.hpp"
#include "framework/runner/aggregate.hpp"

namespace wb {
namespace {

using Clock = std::chrono::steady_clock;

/// Cells of one scene run that one worker computes from one recording.
struct Job {
  std::size_t run = 0;
  std::vector<std::size_t> methods;  ///< indices into plan.methods
  double work = 0.0;                 ///< expected decompositions
};

/// At most this many distinct failure messages are kept per cell; the rest are pooled.
constexpr std::size_t kMaxFailureGroups = 50;
/// Staged series rows are flushed to the connection's TEMP tables in groups of this size.
constexpr std::size_t kStageFlushRows = 8192;

/// One method's state along a recording.
struct MethodState {
  std::size_t index = 0;
  std::unique_ptr<Method> method;
  Decomposition d;
  SampleMeasures m;
  CellAccumulator acc;
  std::vector<SeriesRow> pending;
  std::int64_t stage = -1;
  bool error = false;
  std::string error_message;
  std::int64_t wall_ns = 0;
  std::map<std::string, FailureRecord> failures;  ///< by status + message

  explicit MethodState(const MeasureSpec& spec) : acc(spec) {}

  void AddFailure(std::int64_t sample, const char* status, const std::string& message) {
    std::string key = std::string(status) + "\n" + message;
    auto it = failures.find(key);
    if (it == failures.end()) {
      if (failures.size() >= kMaxFailureGroups) {
        key = std::string(status) + "\n(other messages)";
        it = failures.find(key);
        if (it == failures.end()) {
          it = failures.emplace(key, FailureRecord{sample, status, "(other messages)", 0}).first;
        }
      } else {
        it = failures.emplace(key, FailureRecord{sample, status, message, 0}).first;
      }
    }
    ++it->second.count;
  }
};

class Worker {
 public:
  Worker(const ExperimentPlan& plan, const MethodCatalog& methods, const SceneCatalog& scenes,
         const std::string& path, const RunOptions& options, std::int64_t experiment_id,
         Progress* progress, std::atomic<std::int64_t>* committed,
         std::atomic<std::int64_t>* failed_cells)
      : plan_(plan),
        methods_(methods),
        scenes_(scenes),
        db_(path, ResultsDb::Mode::kReadWrite),
        options_(options),
        experiment_id_(experiment_id),
        progress_(progress),
        committed_(committed),
        failed_cells_(failed_cells) {}

  bool Stopped() const {
    return options_.stop != nullptr && options_.stop->load(std::memory_order_relaxed);
  }

  /// Records the job's scene run once and runs every method of the job over it: creates the
  /// methods, records and decomposes in batches, then finishes and commits one cell per method.
  /// An interrupted recording commits nothing.
  void RunJob(const Job& job) {
    const SceneRunPlan& run = plan_.runs[job.run];
    JobState js;
    CreateMethods(job, &js);
    js.run_stage = Every() > 0 && !db_.HasSceneRun(run.run_key) ? db_.NewStage() : -1;
    const std::string scene_error = RecordScene(run, &js);
    if (Stopped()) {  // interrupted: nothing of this recording is committed
      for (auto& st : js.states) db_.DropStage(st->stage);
      db_.DropStage(js.run_stage);
      return;
    }
    if (js.run_stage >= 0 && !js.run_rows.empty()) db_.StageRunSeries(js.run_stage, js.run_rows);
    CommitCells(job, MakeRunRecord(run, js), scene_error, &js);
    if (!scene_error.empty()) db_.DropStage(js.run_stage);
  }

 private:
  /// One job's state along its recording: the methods' states, the batch of samples not yet
  /// decomposed and the scene run's own series rows.
  struct JobState {
    std::vector<std::unique_ptr<MethodState>> states;
    std::int64_t run_stage = -1;  ///< stage of the scene run's series rows; -1 when not stored
    std::vector<Sample> batch;
    std::size_t filled = 0;       ///< samples of `batch` in use
    std::int64_t next_index = 0;  ///< sample index of batch[0]
    int effectors = 0;            ///< n of the first sample
    std::vector<RunSeriesRow> run_rows;
    /// The scene's named signals (SceneInfo::signals), stored with the run when some sample
    /// carried values for them.
    std::vector<RunSignalRecord> signal_infos;
    bool any_signals = false;
    Decomposition applied;  ///< h_M = h: the method-independent shares of the applied wrench
    SampleMeasures shares;
  };

  int Every() const { return plan_.spec.series.every; }

  /// Creates each method of the job (an error is kept in its state, the per-(scene, method)
  /// guard) and, when series are stored, its stage.
  void CreateMethods(const Job& job, JobState* js) {
    const SceneRunPlan& run = plan_.runs[job.run];
    for (std::size_t j : job.methods) {
      auto st = std::make_unique<MethodState>(plan_.spec.measures);
      st->index = j;
      const MethodPlan& mp = plan_.methods[j];
      try {  // the per-(scene, method) guard
        st->method = CreateMethod(methods_, mp.method, mp.values, mp.key_path + ".params.");
        st->method->SetWarmStart(run.time_series);
      } catch (const std::exception& e) {
        st->error = true;
        st->error_message = std::string("cannot create the method: ") + e.what();
      }
      if (Every() > 0) st->stage = db_.NewStage();
      js->states.push_back(std::move(st));
    }
  }

  /// Creates the scene and records it, decomposing every `batch_samples` samples. Returns the
  /// scene's error ("" when it recorded); an environment error (staging rows failed) propagates.
  std::string RecordScene(const SceneRunPlan& run, JobState* js) {
    const std::size_t batch_size = std::max<std::size_t>(1, options_.batch_samples);
    try {  // the per-(scene, method) guard, for the scene's part
      const SceneEntry* entry = FindScene(scenes_, run.scene);
      if (entry == nullptr) throw InputError("scene '" + run.scene + "' is not in the catalogue");
      std::unique_ptr<Scene> scene = entry->create(run.values, run.key_path + ".params.");
      for (const auto& signal : scene->info().signals) {
        js->signal_infos.push_back(RunSignalRecord{signal.name, signal.unit, signal.description});
      }
      scene->Record(run.seed, [&](const Sample& s) {
        if (Stopped()) return false;
        if (js->next_index == 0 && js->filled == 0) js->effectors = static_cast<int>(s.problem.n());
        if (js->filled == js->batch.size()) {
          js->batch.push_back(s);
        } else {
          js->batch[js->filled] = s;
        }
        ++js->filled;
        if (js->filled == batch_size) ProcessBatch(js);
        return !Stopped();
      });
      if (js->filled > 0 && !Stopped()) ProcessBatch(js);
    } catch (const EnvironmentError&) {
      throw;  // staging rows failed (disk, permissions): stop the run, not just this cell
    } catch (const std::exception& e) {
      return std::string("scene '") + run.scene + "' failed: " + e.what();
    }
    return {};
  }

  /// Stages the batch's scene-run rows and runs every method over the batch.
  void ProcessBatch(JobState* js) {
    if (js->run_stage >= 0) StageRunRows(js);
    for (auto& st : js->states) {
      if (!st->error) DecomposeBatch(*js, st.get());
    }
    progress_->AddWork(static_cast<double>(js->filled * js->states.size()));
    js->next_index += static_cast<std::int64_t>(js->filled);
    js->filled = 0;
  }

  /// The scene run's series row of every `series.every`-th sample of the batch: time, truth,
  /// reference, pose, signals, the applied wrenches and their method-independent shares.
  void StageRunRows(JobState* js) {
    const int every = Every();
    for (std::size_t k = 0; k < js->filled; ++k) {
      const std::int64_t index = js->next_index + static_cast<std::int64_t>(k);
      if (index % every != 0) continue;
      const Sample& s = js->batch[k];
      const Eigen::Index n = s.problem.n();
      js->applied.Resize(n);
      js->applied.h_M = s.problem.h;
      js->applied.h_I.setZero();
      js->shares.Resize(n);
      ComputeMeasures(s.problem, js->applied, plan_.spec.measures.settings, &js->shares);
      js->run_rows.push_back(MakeRunSeriesRow(s, index, js->shares));
      js->any_signals = js->any_signals || !s.signals.empty();
    }
    if (js->run_rows.size() >= kStageFlushRows) {
      db_.StageRunSeries(js->run_stage, js->run_rows);
      js->run_rows.clear();
    }
  }

  static RunSeriesRow MakeRunSeriesRow(const Sample& s, std::int64_t index,
                                       const SampleMeasures& shares) {
    RunSeriesRow row;
    row.sample_index = index;
    row.time_s = s.time_s;
    row.F_I_truth = s.F_I_truth;
    row.T_I_truth = s.T_I_truth;
    row.F_I_reference = s.F_I_reference;
    row.T_I_reference = s.T_I_reference;
    row.energy_flow_internal = shares.energy_flow_internal;
    auto copy = [](const Eigen::VectorXd& v) {
      return std::vector<double>(v.data(), v.data() + v.size());
    };
    row.alpha_f = copy(shares.alpha_f);
    row.alpha_t = copy(shares.alpha_t);
    row.beta = copy(shares.beta);
    row.beta_lin = copy(shares.beta_lin);
    row.beta_rot = copy(shares.beta_rot);
    for (int c = 0; c < 3; ++c) {
      row.object_position[static_cast<std::size_t>(c)] = s.object_position[c];
    }
    row.object_heading = s.object_heading_rad;
    row.signals = s.signals;
    const Eigen::Index n = s.problem.n();
    row.applied.resize(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) {
      for (int c = 0; c < 6; ++c) {
        row.applied[static_cast<std::size_t>(i)][static_cast<std::size_t>(c)] = s.problem.h(c, i);
      }
    }
    return row;
  }

  /// One method over the batch, inside the per-(scene, method) guard: its wall time grows by
  /// the whole batch, its pending series rows are flushed when many.
  void DecomposeBatch(const JobState& js, MethodState* st) {
    const auto start = Clock::now();
    try {  // the per-(scene, method) guard
      for (std::size_t k = 0; k < js.filled; ++k) {
        DecomposeSample(js.batch[k], js.next_index + static_cast<std::int64_t>(k), st);
      }
    } catch (const std::exception& e) {
      st->error = true;
      st->error_message = std::string("method threw: ") + e.what();
    }
    st->wall_ns +=
        std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start).count();
    if (st->pending.size() >= kStageFlushRows) {
      db_.StageSeries(st->stage, st->pending);
      st->pending.clear();
    }
  }

  /// One timed decomposition of sample `index`, its measures, failure and series row.
  void DecomposeSample(const Sample& s, std::int64_t index, MethodState* st) {
    const MeasureSpec& ms = plan_.spec.measures;
    const int every = Every();
    const Eigen::Index n_effectors = s.problem.n();
    if (st->method->prepared_n() != n_effectors || st->d.h_M.cols() != n_effectors) {
      // One-time setup for a new n (the first sample): timed apart, so that
      // solve_ns_* are the method's per-sample work alone.
      const auto p0 = Clock::now();
      st->method->Prepare(n_effectors);
      st->d.Resize(n_effectors);
      st->acc.AddSetup(
          std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - p0).count());
    }
    const auto t0 = Clock::now();
    st->method->Decompose(s.problem, &st->d);
    const auto t1 = Clock::now();
    const std::int64_t ns = std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count();
    const bool ok = st->d.status == Status::kOk;
    if (ok) {
      if (st->m.alpha_f.size() != s.problem.n()) st->m.Resize(s.problem.n());
      ComputeMeasures(s.problem, st->d, ms.settings, &st->m);
    } else {
      st->AddFailure(index, StatusName(st->d.status), st->d.message);
    }
    st->acc.Add(s, st->d, st->m, ns);
    if (every > 0 && index % every == 0) {
      SeriesRow row;
      row.sample_index = index;
      row.time_s = s.time_s;
      row.status = StatusName(st->d.status);
      constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
      row.F_I = ok ? st->m.F_I : kNaN;
      row.T_I = ok ? st->m.T_I : kNaN;
      row.gamma = ok ? st->m.gamma : kNaN;
      row.cost = ok ? st->m.cost_manipulation : kNaN;
      row.plausibility_violation = ok ? st->m.plausibility_violation : kNaN;
      row.iterations = st->d.iterations;
      row.solve_ns = ns;
      st->pending.push_back(row);
    }
  }

  /// The scene run as stored with its cells.
  SceneRunRecord MakeRunRecord(const SceneRunPlan& run, const JobState& js) const {
    SceneRunRecord run_record;
    run_record.run_key = run.run_key;
    run_record.scene = run.scene;
    run_record.scenario = run.scenario;
    run_record.seed = static_cast<std::int64_t>(run.seed);
    run_record.base_seed = static_cast<std::int64_t>(run.base_seed);
    run_record.repetition = run.repetition;
    run_record.time_series = run.time_series;
    run_record.samples = js.next_index;
    run_record.effectors = js.effectors;
    run_record.code_version = plan_.code_version;
    run_record.params = run.effective;
    if (js.any_signals) run_record.signals = js.signal_infos;
    return run_record;
  }

  /// Finishes each method (a scene error becomes every method's error) and commits its cell;
  /// the first cell moves the scene run's rows, when the recording completed.
  void CommitCells(const Job& job, const SceneRunRecord& run_record, const std::string& scene_error,
                   JobState* js) {
    bool run_series_moved = false;
    for (auto& st : js->states) {
      if (!scene_error.empty() && !st->error) {
        st->error = true;
        st->error_message = scene_error;
      }
      if (!st->error) FinishMethod(st.get());
      if (st->stage >= 0 && !st->pending.empty()) db_.StageSeries(st->stage, st->pending);
      st->pending.clear();
      const CellRecord cell = MakeCellRecord(job, run_record, st.get());
      // Scene-run rows are moved by the first cell that inserts the run, and only when the
      // recording completed.
      const std::int64_t rs = !run_series_moved && scene_error.empty() ? js->run_stage : -1;
      db_.CommitCell(cell, st->stage, rs);
      run_series_moved = true;
      if (st->error) failed_cells_->fetch_add(1);
      progress_->CellDone();
      const std::int64_t count = committed_->fetch_add(1) + 1;
      if (options_.on_cell_committed) options_.on_cell_committed(count);
    }
  }

  /// The method's end-of-cell check, inside the per-(scene, method) guard, timed with its work.
  static void FinishMethod(MethodState* st) {
    const auto start = Clock::now();
    try {  // the per-(scene, method) guard, for what the method checks at the end
      st->method->Finish();
    } catch (const std::exception& e) {
      st->error = true;
      st->error_message = std::string("method failed at the end of the cell: ") + e.what();
    }
    st->wall_ns +=
        std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start).count();
  }

  /// The cell of one method: its run, configuration, measure settings, status and aggregates.
  CellRecord MakeCellRecord(const Job& job, const SceneRunRecord& run_record,
                            MethodState* st) const {
    const MeasureSpec& ms = plan_.spec.measures;
    const MethodPlan& mp = plan_.methods[st->index];
    CellRecord cell;
    cell.cell_key = plan_.cell_key(job.run, st->index);
    cell.run = run_record;
    cell.method.config_key = mp.config_key;
    cell.method.method = mp.method;
    cell.method.citation = mp.citation;
    cell.method.params = mp.effective;
    cell.experiment_id = experiment_id_;
    cell.code_version = plan_.code_version;
    cell.cost_s = ms.settings.cost.s;
    cell.cost_w = ms.settings.cost.w;
    cell.tolerance_abs_N = ms.tolerance_abs_N;
    cell.tolerance_abs_Nm = ms.tolerance_abs_Nm;
    cell.tolerance_rel = ms.tolerance_rel;
    cell.series_every = Every();
    cell.status = st->error ? "error" : "ok";
    cell.samples = st->acc.samples();
    cell.wall_ns = st->wall_ns;
    cell.aggregates = st->acc.Finish();
    for (auto& [key, failure] : st->failures) cell.failures.push_back(failure);
    if (st->error) {
      cell.failures.push_back(FailureRecord{-1, "error", st->error_message, 1});
      // An errored cell counts as a failure in the summary.
      for (auto& [metric, value] : cell.aggregates) {
        if (metric == "failures") value += 1.0;
      }
    }
    return cell;
  }

  const ExperimentPlan& plan_;
  const MethodCatalog& methods_;
  const SceneCatalog& scenes_;
  ResultsDb db_;
  const RunOptions& options_;
  std::int64_t experiment_id_;
  Progress* progress_;
  std::atomic<std::int64_t>* committed_;
  std::atomic<std::int64_t>* failed_cells_;
};

}  // namespace

ShardSpec ParseShard(const std::string& text, const std::string& option) {
  const auto slash = text.find('/');
  char* end = nullptr;
  ShardSpec s;
  bool ok = slash != std::string::npos && slash > 0 && slash + 1 < text.size();
  if (ok) {
    const long i = std::strtol(text.c_str(), &end, 10);
    ok = end == text.c_str() + slash;
    const long n = std::strtol(text.c_str() + slash + 1, &end, 10);
    ok = ok && *end == '\0' && n >= 1 && i >= 0 && i < n && n < 1000000;
    s.index = static_cast<int>(i);
    s.count = static_cast<int>(n);
  }
  if (!ok) {
    throw InputError("'" + text + "' is not a shard i/N with 0 <= i < N", option,
                     "e.g. --shard 0/4 … --shard 3/4");
  }
  return s;
}

namespace {

/// The experiment's row as begun in the database.
ExperimentRecord MakeExperimentRecord(const ExperimentPlan& plan, const RunOptions& options,
                                      int workers) {
  ExperimentRecord record;
  record.name = plan.spec.name;
  record.description = plan.spec.description;
  record.file = plan.spec.file;
  record.config_toml = plan.spec.effective_toml;
  record.config_hash = plan.spec.config_hash;
  record.git_commit = options.build.git_commit;
  record.git_dirty = options.build.git_dirty;
  record.code_version = plan.code_version;
  record.compiler = options.build.compiler;
  record.build_type = options.build.build_type;
  record.host = options.build.host;
  record.command_line = options.command_line;
  record.shard_index = options.shard.index;
  record.shard_count = options.shard.count;
  record.jobs = workers;
  return record;
}

/// Every cell of the plan with its run and method labels, in plan order.
std::vector<MembershipRow> Membership(const ExperimentPlan& plan) {
  std::vector<MembershipRow> membership;
  membership.reserve(plan.cell_count());
  for (std::size_t i = 0; i < plan.runs.size(); ++i) {
    for (std::size_t j = 0; j < plan.methods.size(); ++j) {
      membership.push_back(
          MembershipRow{plan.cell_key(i, j), plan.runs[i].label, plan.methods[j].label,
                        static_cast<std::int64_t>(membership.size()), plan.runs[i].entry});
    }
  }
  return membership;
}

/// What this shard computes: its cells, and the jobs of those not stored yet, largest first.
struct ShardWork {
  std::vector<std::size_t> cells;  ///< the shard's cells (indices into plan.cell_keys)
  std::vector<Job> jobs;
  std::int64_t to_compute = 0;  ///< cells of the jobs
  double total_work = 0.0;      ///< expected decompositions of the jobs
};

/// This shard's cells, minus the stored ones (unless --force), grouped into one job per scene
/// run; with fewer recordings than workers the largest method lists are halved (the scene is
/// recorded once per part, deterministically, so every part sees the same samples).
ShardWork PlanShardWork(const ExperimentPlan& plan, const RunOptions& options, ResultsDb& db,
                        int workers) {
  ShardWork work;
  std::vector<std::string> shard_keys;
  for (std::size_t k = 0; k < plan.cell_count(); ++k) {
    if (static_cast<int>(k % static_cast<std::size_t>(options.shard.count)) ==
        options.shard.index) {
      work.cells.push_back(k);
      shard_keys.push_back(plan.cell_keys[k]);
    }
  }
  const std::set<std::string> done =
      options.force ? std::set<std::string>{} : db.CompletedCells(shard_keys);
  std::map<std::size_t, Job> by_run;
  for (std::size_t k : work.cells) {
    if (done.count(plan.cell_keys[k]) != 0) continue;
    const std::size_t run = k / plan.methods.size();
    Job& job = by_run[run];
    job.run = run;
    job.methods.push_back(k % plan.methods.size());
    ++work.to_compute;
  }
  for (auto& [run, job] : by_run) work.jobs.push_back(std::move(job));
  std::vector<Job>& jobs = work.jobs;
  while (static_cast<int>(jobs.size()) < workers) {
    auto largest = std::max_element(jobs.begin(), jobs.end(), [](const Job& a, const Job& b) {
      return a.methods.size() < b.methods.size();
    });
    if (largest == jobs.end() || largest->methods.size() < 2) break;
    Job second;
    second.run = largest->run;
    const auto half =
        largest->methods.begin() + static_cast<std::ptrdiff_t>(largest->methods.size() / 2);
    second.methods.assign(half, largest->methods.end());
    largest->methods.erase(half, largest->methods.end());
    jobs.push_back(std::move(second));
  }
  for (auto& job : jobs) {
    job.work = plan.runs[job.run].expected_samples * static_cast<double>(job.methods.size());
    work.total_work += job.work;
  }
  std::stable_sort(jobs.begin(), jobs.end(),
                   [](const Job& a, const Job& b) { return a.work > b.work; });
  return work;
}

/// The workers' common counters.
struct WorkerTotals {
  std::atomic<std::int64_t> committed{0};
  std::atomic<std::int64_t> failed_cells{0};
  std::exception_ptr first_error;  ///< the first error that stopped a worker (database trouble)
};

/// Runs the jobs on `workers` threads, each with its own database connection, printing
/// progress until all have stopped; the first error stops every worker.
void RunWorkers(const ExperimentPlan& plan, const MethodCatalog& methods,
                const SceneCatalog& scenes, const std::string& database_path,
                const RunOptions& options, std::int64_t experiment_id, const std::vector<Job>& jobs,
                int workers, Progress* progress, WorkerTotals* totals) {
  std::atomic<std::size_t> next_job{0};
  std::atomic<int> running{0};
  std::mutex mutex;
  std::condition_variable finished;
  auto stopped = [&] {
    return options.stop != nullptr && options.stop->load(std::memory_order_relaxed);
  };
  std::vector<std::thread> threads;
  threads.reserve(static_cast<std::size_t>(workers));
  running = workers;
  for (int w = 0; w < workers; ++w) {
    threads.emplace_back([&] {
      try {
        Worker worker(plan, methods, scenes, database_path, options, experiment_id, progress,
                      &totals->committed, &totals->failed_cells);
        while (!stopped()) {
          const std::size_t k = next_job.fetch_add(1);
          if (k >= jobs.size()) break;
          worker.RunJob(jobs[k]);
        }
      } catch (...) {
        // Database trouble (disk full, locked for longer than the busy timeout): stop all.
        std::lock_guard<std::mutex> lock(mutex);
        if (!totals->first_error) totals->first_error = std::current_exception();
        next_job = jobs.size();
      }
      std::lock_guard<std::mutex> lock(mutex);
      --running;
      finished.notify_all();
    });
  }
  {
    std::unique_lock<std::mutex> lock(mutex);
    while (running > 0) {
      finished.wait_for(lock, std::chrono::duration<double>(progress->interval_s()));
      lock.unlock();
      progress->Print();
      lock.lock();
    }
  }
  for (auto& t : threads) t.join();
}

}  // namespace

RunResult RunExperiment(const ExperimentPlan& plan, const MethodCatalog& methods,
                        const SceneCatalog& scenes, const std::string& database_path,
                        const RunOptions& options) {
  const auto start = Clock::now();
  RunResult result;
  const std::filesystem::path parent = std::filesystem::path(database_path).parent_path();
  if (!parent.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
  }
  ResultsDb db(database_path, ResultsDb::Mode::kReadWrite);
  int workers = options.jobs > 0
                    ? options.jobs
                    : static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  result.experiment_id = db.BeginExperiment(MakeExperimentRecord(plan, options, workers));
  db.SetMembership(plan.spec.name, Membership(plan));

  const ShardWork work = PlanShardWork(plan, options, db, workers);
  workers = std::max(1, std::min(workers, static_cast<int>(work.jobs.size())));
  std::ostream& out = options.progress_out != nullptr ? *options.progress_out : std::cerr;
  Progress progress(out, work.jobs.empty() ? ProgressStyle::kNone : options.progress,
                    work.total_work, work.to_compute);
  WorkerTotals totals;
  if (!work.jobs.empty()) {
    RunWorkers(plan, methods, scenes, database_path, options, result.experiment_id, work.jobs,
               workers, &progress, &totals);
    const bool stopped = options.stop != nullptr && options.stop->load(std::memory_order_relaxed);
    progress.Print(true, !stopped && !totals.first_error);
  }

  result.interrupted = totals.committed.load() < work.to_compute;
  result.outcome.status = totals.first_error   ? "failed"
                          : result.interrupted ? "interrupted"
                                               : "finished";
  result.outcome.cells_total = static_cast<std::int64_t>(plan.cell_count());
  result.outcome.cells_in_shard = static_cast<std::int64_t>(work.cells.size());
  result.outcome.cells_computed = totals.committed.load();
  result.outcome.cells_skipped = static_cast<std::int64_t>(work.cells.size()) - work.to_compute;
  result.outcome.cells_failed = totals.failed_cells.load();
  db.FinishExperiment(result.experiment_id, result.outcome);
  result.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  if (totals.first_error) std::rethrow_exception(totals.first_error);
  return result;
}

}  // namespace wb
