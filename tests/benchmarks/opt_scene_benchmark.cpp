/// \file
/// Google Benchmark of `opt` [Donner2018 eq. 17–21] on the shipped scenes' recorded samples
/// (tests/regression/scene_problems.txt, written by opt_scene_export): per scene family, the
/// ipm cold (no warm start) and warm (each sample warm-started from the previous one of the
/// family) and the answers that needed the Ipopt fallback. `Prepare(n)` and one untimed pass
/// over the family come before the timed loop, so one-time setup is not in the times.
/// Counters: iterations per solve, failures and fallbacks (both should be 0).
///   opt_scene_benchmark [--benchmark_*…] [--scenes FILE]

#include <benchmark/benchmark.h>

#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "methods/optimization/opt_method.hpp"

namespace wb {
namespace {

// The problem lines of `path` (LABEL SAMPLE n r h), grouped by label in file order.
std::map<std::string, std::vector<Problem>> ReadFamilies(const std::string& path) {
  std::map<std::string, std::vector<Problem>> out;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string label;
    long sample = 0, n = 0;
    if (!(fields >> label >> sample >> n) || n < 1) continue;
    Problem p;
    p.Resize(n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (int r = 0; r < 3; ++r) fields >> p.r(r, i);
    for (Eigen::Index i = 0; i < n; ++i)
      for (int r = 0; r < 6; ++r) fields >> p.h(r, i);
    if (fields) out[label].push_back(p);
  }
  return out;
}

void Run(benchmark::State& state, const std::vector<Problem>* family, bool warm) {
  OptMethod method(OptMethod::Params{});  // the studies' settings: s = 0, w = 0.5, fallback ipopt
  method.SetWarmStart(warm);
  const Eigen::Index n = family->front().n();
  Decomposition d;
  d.Resize(n);
  method.Prepare(n);
  for (const Problem& p : *family) method.Decompose(p, &d);  // untimed pass
  size_t k = 0;
  double iterations = 0;
  int64_t failures = 0, fallbacks = 0;
  for (auto _ : state) {
    method.Decompose((*family)[k], &d);
    benchmark::DoNotOptimize(d.h_M.data());
    iterations += d.iterations;
    failures += d.status != Status::kOk;
    fallbacks += d.fallback;
    k = (k + 1) % family->size();
  }
  state.counters["iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  state.counters["failures"] = static_cast<double>(failures);
  state.counters["fallbacks"] = static_cast<double>(fallbacks);
}

}  // namespace
}  // namespace wb

int main(int argc, char** argv) {
  std::string path = WB_SCENE_PROBLEMS;
  std::vector<char*> args;
  for (int k = 0; k < argc; ++k) {
    if (std::strcmp(argv[k], "--scenes") == 0 && k + 1 < argc) {
      path = argv[++k];
    } else {
      args.push_back(argv[k]);
    }
  }
  static const auto families = wb::ReadFamilies(path);
  if (families.empty()) {
    std::fprintf(stderr, "no scene problems in %s\n", path.c_str());
    return 2;
  }
  for (const auto& [label, problems] : families) {
    benchmark::RegisterBenchmark(("OptScene/" + label + "/cold").c_str(), wb::Run, &problems, false)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("OptScene/" + label + "/warm").c_str(), wb::Run, &problems, true)
        ->Unit(benchmark::kMicrosecond);
  }
  int count = static_cast<int>(args.size());
  benchmark::Initialize(&count, args.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
