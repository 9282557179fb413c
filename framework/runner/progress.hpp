#pragma once
/// \file
/// Progress of a run: a bar with ETA redrawn in place on a terminal, plain periodic lines
/// otherwise (logs, Slurm output files).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <ostream>
#include <string>

namespace wb {

/// How progress is shown.
enum class ProgressStyle {
  kAuto,   ///< bar when the stream is a terminal (stderr), lines otherwise
  kBar,    ///< one line redrawn with '\r'
  kLines,  ///< a plain line every interval
  kNone,   ///< nothing
};

/// Thread-safe counters plus a printer; workers add, one thread calls Print().
class Progress {
 public:
  /// `total_work` is the expected number of (sample, method) decompositions; `cells` the cells
  /// to compute.
  Progress(std::ostream& out, ProgressStyle style, double total_work, std::int64_t cells);

  /// Adds finished work (thread-safe).
  void AddWork(double work) {
    // fetch_add on atomic<double> is C++20 but not lock-free everywhere; integers suffice.
    done_.fetch_add(static_cast<std::int64_t>(work), std::memory_order_relaxed);
  }
  /// Counts one committed cell (thread-safe).
  void CellDone() { cells_done_.fetch_add(1, std::memory_order_relaxed); }
  /// Prints if the interval has passed (or always with `force`); `final` ends the bar's line.
  void Print(bool force = false, bool final = false);
  /// Seconds between prints.
  double interval_s() const { return interval_s_; }

 private:
  std::ostream& out_;
  ProgressStyle style_;
  double total_;
  std::int64_t cells_;
  std::atomic<std::int64_t> done_{0};
  std::atomic<std::int64_t> cells_done_{0};
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_print_;
  double interval_s_;
  bool printed_ = false;
};

/// "1.2 s", "3 min 4 s", "2 h 5 min".
std::string FormatDuration(double seconds);

}  // namespace wb
