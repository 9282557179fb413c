#pragma once
/// \file
/// The runner (ARCHITECTURE.md "How a sample flows"): for each scene run it records the scene
/// once and feeds the recorded samples, in batches, to every method still missing for that run
/// (each method instance warm-started along time series), computes the measures and the errors
/// against the ground truth, and commits each (scene run, method) cell in one transaction.
/// Cells already stored are skipped (resume), `force` recomputes them; `shard i/N` computes
/// every N-th cell. The catalogues are arguments so tests inject fake methods and scenes.

#include <atomic>
#include <cstdint>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "framework/catalog.hpp"
#include "framework/experiment/experiment.hpp"
#include "framework/results/database.hpp"
#include "framework/runner/build_info.hpp"
#include "framework/runner/progress.hpp"
#include "framework/scene.hpp"

namespace wb {

/// Shard i of N (0 ≤ i < N): the cells whose index k (row-major over runs × methods) has
/// k mod N = i.
struct ShardSpec {
  int index = 0;
  int count = 1;
};

/// Parses "i/N"; throws InputError naming `option` when malformed or out of range.
ShardSpec ParseShard(const std::string& text, const std::string& option = "--shard");

/// How to run.
struct RunOptions {
  int jobs = 0;                                   ///< worker threads; 0 = hardware concurrency
  bool force = false;                             ///< recompute stored cells
  ShardSpec shard;                                ///< which cells
  ProgressStyle progress = ProgressStyle::kAuto;  ///< progress display
  std::ostream* progress_out = nullptr;           ///< default std::cerr
  const std::atomic<bool>* stop = nullptr;        ///< set asynchronously to stop (Ctrl-C); optional
  std::size_t batch_samples = 1024;               ///< samples recorded before methods run over them
  BuildInfo build;                                ///< recorded; its code_version() is the plan's
  std::string command_line;                       ///< recorded
  /// Test hook: called (from a worker) after each committed cell with the running count.
  std::function<void(std::int64_t committed)> on_cell_committed;
};

/// What happened.
struct RunResult {
  std::int64_t experiment_id = 0;  ///< row in `experiments`
  ExperimentOutcome outcome;       ///< counters as recorded
  bool interrupted = false;        ///< stopped before every cell was done
  double wall_s = 0.0;             ///< wall time of the whole run
};

/// Runs `plan` into the database at `database_path` (created if needed). Throws
/// EnvironmentError on database trouble (disk, permissions, locks); a method or scene that
/// throws becomes a cell with status "error" and a failure row, and the run carries on.
[[nodiscard]] RunResult RunExperiment(const ExperimentPlan& plan, const MethodCatalog& methods,
                        const SceneCatalog& scenes, const std::string& database_path,
                        const RunOptions& options);

}  // namespace wb
