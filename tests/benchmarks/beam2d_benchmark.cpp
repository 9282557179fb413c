/// \file
/// beam2d (analytic pTtTC) against opt (s = 0, w = 0.999999, default backend) on the same seeded
/// planar two-effector problems, in one run [Donner2018 Sec. III-C, VII-B]. Run:
///   build/<dir>/tests/benchmarks/beam2d_benchmark --benchmark_min_time=0.5
/// and compare the per-decomposition times of BM_Beam2d and BM_OptNearPttc.

#include <benchmark/benchmark.h>

#include <vector>

#include "framework/catalog.hpp"
#include "methods/beam2d/beam2d.hpp"
#include "tests/support/canonical_problems.hpp"

namespace wb {
namespace {

constexpr std::uint64_t kSeed = 20181017;
constexpr int kProblems = 256;

/// Planar problems: positions in [−1, 1]², forces ~ N(0, 3 N), torques about z ~ N(0, 1 N m).
const std::vector<Problem>& Problems() {
  static const std::vector<Problem> problems = testing::PlanarTwoEffectorProblems(kSeed, kProblems);
  return problems;
}

void RunMethod(benchmark::State& state, Method& method) {
  const std::vector<Problem>& problems = Problems();
  Decomposition d;
  d.Resize(2);
  method.Prepare(2);
  size_t k = 0;
  int failures = 0;
  for (auto _ : state) {
    if (method.Decompose(problems[k], &d) != Status::kOk) ++failures;
    benchmark::DoNotOptimize(d.h_M.data());
    k = (k + 1) % problems.size();
  }
  state.counters["failures"] = failures;
}

void BM_Beam2d(benchmark::State& state) {
  Beam2dMethod method{Beam2dMethod::Params{}};
  RunMethod(state, method);
}
BENCHMARK(BM_Beam2d);

void BM_OptNearPttc(benchmark::State& state) {
  ParamValues values;
  values["s"] = ParseCommandLineValue("0");
  values["w"] = ParseCommandLineValue("0.999999");
  std::unique_ptr<Method> method = CreateMethod(BuiltinMethods(), "opt", values);
  RunMethod(state, *method);
}
BENCHMARK(BM_OptNearPttc);

}  // namespace
}  // namespace wb

BENCHMARK_MAIN();
