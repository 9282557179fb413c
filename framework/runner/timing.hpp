#pragma once
/// \file
/// The timing pass (`bench timing`): Google Benchmark runs of every method over the
/// number of effectors n, registered at run time from the catalogue, with Google Benchmark's
/// own `--benchmark_*` flags and output formats; the results are returned for the `timings`
/// table. Google Benchmark stays inside timing.cpp.

#include <cstdint>
#include <string>
#include <vector>

#include "framework/catalog.hpp"
#include "framework/results/database.hpp"
#include "framework/runner/build_info.hpp"

namespace wb {

/// What to time.
struct TimingOptions {
  std::vector<std::string> methods;                 ///< method ids; empty = every available method
  std::vector<int> n{2, 3, 4, 8, 16, 32, 64, 100};  ///< effector counts
  std::uint64_t seed = 1;                           ///< seed of the random grasps (printed)
  int problems = 64;                                ///< distinct random problems per n, cycled
  std::vector<std::string> benchmark_args;          ///< `--benchmark_*` flags, passed through
  BuildInfo build;                                  ///< recorded with each row
};

/// Registers one benchmark per (method, n), runs them with the given flags (console, JSON or
/// CSV output as `--benchmark_format` says; `--benchmark_out` works as usual) and returns one
/// record per reported run. Problems are random grasps with inertias, commanded accelerations
/// and a twist, so every method applies; a method that does not apply to some n (its effector
/// range, or a non-ok status) is reported by Google Benchmark as an error and not recorded.
/// Throws InputError for unknown or unavailable methods and unrecognised flags.
std::vector<TimingRecord> RunTimingBenchmarks(const MethodCatalog& catalog,
                                              const TimingOptions& options);

}  // namespace wb
