/// \file
/// Google Benchmark of `opt` [Donner2018 eq. 17–21] per solve: ipm cold, ipm warm along a smooth
/// 1 kHz series, and the ipopt backend, for n = 2, 3, 4, 10, 32, 100 in the same run.
/// Counters: iterations per solve and time per iteration. BM_PackedFmaPeak measures the core's
/// peak rate of the solver's packed arithmetic in the same run, against which the ipm's
/// floating-point rate (scripts/opt_instruction_mix.py counts its operations per iteration)
/// reads as a fraction.

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "methods/optimization/detail/lane_pack.hpp"
#include "methods/optimization/opt_method.hpp"
#include "tests/support/canonical_problems.hpp"

// The pack helpers take and return packs by value; they are always inlined, so the note that a
// 32-byte vector argument's ABI depends on AVX does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace wb {
namespace {

// A smooth series: a random grasp whose wrenches drift sinusoidally (0.5 Hz sampled at 1 kHz).
std::vector<Problem> Series(int n, int samples) {
  std::mt19937_64 rng(1000 + n);  // seed 1000 + n
  const Problem base = testing::RandomProblem(rng, n);
  const Problem drift = testing::RandomProblem(rng, n);
  std::vector<Problem> out;
  for (int k = 0; k < samples; ++k) {
    Problem p = base;
    p.h += 0.3 * std::sin(2 * M_PI * 0.5 * k * 1e-3) * drift.h;
    out.push_back(p);
  }
  return out;
}

void Run(benchmark::State& state, const char* backend, bool warm) {
  const int n = static_cast<int>(state.range(0));
  const std::vector<Problem> series = Series(n, 1000);
  OptMethod::Params params;
  params.backend = backend;
  OptMethod method(params);
  method.SetWarmStart(warm);
  Decomposition d;
  d.Resize(n);
  method.Prepare(n);
  size_t k = 0;
  double iterations = 0;
  int64_t failures = 0;
  for (auto _ : state) {
    method.Decompose(series[k], &d);
    benchmark::DoNotOptimize(d.h_M.data());
    iterations += d.iterations;
    failures += d.status != Status::kOk;
    k = (k + 1) % series.size();
  }
  state.counters["iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  state.counters["failures"] = static_cast<double>(failures);
  state.counters["s_per_iteration"] =
      benchmark::Counter(iterations, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// Independent chains of BM_PackedFmaPeak: enough to cover the fused multiply-add latency.
constexpr int kFmaChains = 12;

// `rounds` rounds of kFmaChains independent chains a ← a m + c of packed fused multiply-adds
// (lanes::Pack, compiled for each x86-64 level like the solver's kernels): the core's peak packed
// floating-point rate (2 operations per lane and fused multiply-add). Returns a lane sum.
WB_LANES_MULTIVERSION double PackedFmaChains(long rounds, double m0) {
  lanes::Pack a[kFmaChains];
  for (int i = 0; i < kFmaChains; ++i) a[i] = lanes::Splat(1e-3 * i);
  const lanes::Pack m = lanes::Splat(m0), c = lanes::Splat(1e-9);
  for (long r = 0; r < rounds; ++r) {
#pragma GCC unroll 12
    for (int i = 0; i < kFmaChains; ++i) a[i] = a[i] * m + c;
  }
  double sum = 0.0;
  for (const lanes::Pack& x : a) sum += lanes::Sum(x);
  return sum;
}

void BM_PackedFmaPeak(benchmark::State& state) {
  constexpr long kRounds = 10000;
  double flops = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(PackedFmaChains(kRounds, 0.999999));
    flops += 2.0 * lanes::kWidth * kFmaChains * kRounds;
  }
  state.counters["flops"] = benchmark::Counter(flops, benchmark::Counter::kIsRate);
}

void BM_OptIpmCold(benchmark::State& s) { Run(s, "ipm", false); }
void BM_OptIpmWarm(benchmark::State& s) { Run(s, "ipm", true); }
void BM_OptIpopt(benchmark::State& s) { Run(s, "ipopt", false); }

// The effector counts of the ipm benchmarks, and of the slower ipopt backend.
void IpmSizes(benchmark::internal::Benchmark* b) {
  for (const int n : {2, 3, 4, 10, 32, 100}) b->Arg(n);
}
void IpoptSizes(benchmark::internal::Benchmark* b) {
  for (const int n : {2, 3, 4, 10}) b->Arg(n);
}

BENCHMARK(BM_OptIpmCold)->Apply(IpmSizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OptIpmWarm)->Apply(IpmSizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PackedFmaPeak)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OptIpopt)->Apply(IpoptSizes)->Unit(benchmark::kMicrosecond)->Iterations(20);

}  // namespace
}  // namespace wb

BENCHMARK_MAIN();
