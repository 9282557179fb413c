/// \file
/// A 1 kHz control loop that decomposes the wrench two robot arms apply to a carried box with
/// `opt`, Donner2018's physically plausible decomposition (eq. 17–21), warm-started from the
/// previous sample. Everything that allocates happens before the loop: the method is created
/// and prepared for n = 2, the Problem and Decomposition are sized, and the result buffers are
/// reserved. The loop writes the new wrenches into the Problem in place, decomposes, and
/// records; it prints nothing until the end.
///
/// The simulated grasp has a known answer. The arms hold the box at r_1,2 = ∓d ŷ and apply
/// f_1,2 = a ± s ŷ (a ⊥ ŷ: lifting and swaying; s > 0: squeezing) and the torques t_i = τ_i ŷ
/// (τ_i > 0, unequal: both twist the box about the line between the grippers). With s = 0 in J
/// (eq. 17), Σ‖f_M,i‖ ≥ ‖Σ f_M,i‖ = 2‖a‖ and Σ‖t_M,i‖ ≥ ŷ·Σ t_M,i = τ_1 + τ_2 (no force
/// moment has a ŷ component, as r_i ∥ ŷ). f_M,i = a, t_M,i = t_i attains both bounds, satisfies
/// (18) and lies in each ball (19)–(21) (a ⊥ ŷ), and it is the only point that does, so the
/// internal wrench is f_I,1,2 = ±s ŷ, t_I,i = 0: F_I = s and T_I = 0 (eq. 28). (The
/// pseudoinverse would share the twist equally instead: T_I = |τ_1 − τ_2| / 2.)
///
/// Usage: controller [--samples N] [--unpaced]
///   --samples N  loop iterations, 1 ms apart (default 2000)
///   --unpaced    do not wait for the next 1 ms tick (measures the solve cost back to back)

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include "allocation_count.hpp"
#include "framework/catalog.hpp"
#include "framework/core/measures.hpp"

namespace {

constexpr double kPeriodS = 1e-3;        // 1 kHz
constexpr double kHalfDistanceM = 0.25;  // grippers at ∓0.25 m on the y axis
constexpr double kTwistMaxNm = 1.3;      // largest twist τ_1 below [N m]

/// The arms' commanded wrench at time t: lifting and swaying force a, squeeze s, twists τ_i.
struct Command {
  double ax, az, squeeze, twist_1, twist_2;
};

/// The simulated command at time t [s]: smooth sinusoids, the squeeze and twists kept positive.
Command CommandAt(double t) {
  const double two_pi = 2.0 * std::numbers::pi;
  return Command{3.0 * std::sin(two_pi * 0.3 * t),         // sway [N]
                 24.5 + 5.0 * std::sin(two_pi * 0.7 * t),  // lift, per arm [N]
                 20.0 + 8.0 * std::sin(two_pi * 0.5 * t),  // squeeze s [N]
                 0.8 + 0.5 * std::sin(two_pi * 0.4 * t),   // twist τ_1 about y [N m]
                 0.5 + 0.3 * std::sin(two_pi * 0.9 * t)};  // twist τ_2 about y [N m]
}

/// The q-quantile (0 ≤ q ≤ 1, nearest rank below) of `values`.
double Percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

/// Advances the absolute time `t` by one control period.
void AddPeriod(timespec* t) {
  t->tv_nsec += static_cast<long>(kPeriodS * 1e9);
  if (t->tv_nsec >= 1000000000L) {
    t->tv_nsec -= 1000000000L;
    ++t->tv_sec;
  }
}

/// True when `a` is later than `b`.
bool Later(const timespec& a, const timespec& b) {
  return a.tv_sec > b.tv_sec || (a.tv_sec == b.tv_sec && a.tv_nsec > b.tv_nsec);
}

/// Command-line options.
struct Options {
  long samples = 2000;  ///< loop iterations
  bool paced = true;    ///< wait for each 1 ms tick
};

/// What the loop records, sized before it starts.
struct Record {
  std::vector<double> solve_us, f_i, squeeze;  ///< per sample: solve time [µs], F_I, s [N]
  double t_i_max = 0.0;                        ///< largest T_I [N m]
  long failed = 0, overruns = 0, iterations = 0;
  int iterations_max = 0;
  std::size_t preparation_allocations = 0, loop_allocations = 0;
};

/// The control loop: writes each sample's wrenches into `problem` in place, decomposes, and
/// records. Allocates nothing (the vectors in `record` are sized by the caller).
void RunLoop(wb::Method& method, wb::Problem& problem, wb::Decomposition& result, bool paced,
             Record* record) {
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  for (std::size_t k = 0; k < record->squeeze.size(); ++k) {
    const Command c = CommandAt(static_cast<double>(k) * kPeriodS);
    problem.h.col(0) << c.ax, c.squeeze, c.az, 0.0, c.twist_1, 0.0;
    problem.h.col(1) << c.ax, -c.squeeze, c.az, 0.0, c.twist_2, 0.0;

    const auto start = std::chrono::steady_clock::now();
    const wb::Status status = method.Decompose(problem, &result);
    const auto stop = std::chrono::steady_clock::now();

    record->solve_us[k] = std::chrono::duration<double, std::micro>(stop - start).count();
    record->squeeze[k] = c.squeeze;
    if (status == wb::Status::kOk) {
      const wb::Disagreement d = wb::ComputeDisagreement(problem.r, result.h_I);  // eq. 28
      record->f_i[k] = d.F_I;
      record->t_i_max = std::max(record->t_i_max, d.T_I);
      record->iterations += result.iterations;
      record->iterations_max = std::max(record->iterations_max, result.iterations);
    } else {
      record->f_i[k] = std::nan("");
      ++record->failed;
    }

    if (paced) {
      AddPeriod(&next);
      timespec now{};
      clock_gettime(CLOCK_MONOTONIC, &now);
      if (Later(now, next)) ++record->overruns;  // this tick's work ran past its deadline
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    }
  }
}

/// Prints the summary of a finished loop.
void PrintSummary(const Options& options, const Record& record) {
  double f_min = INFINITY, f_max = -INFINITY, s_min = INFINITY, s_max = -INFINITY, err = 0.0;
  for (std::size_t k = 0; k < record.squeeze.size(); ++k) {
    s_min = std::min(s_min, record.squeeze[k]);
    s_max = std::max(s_max, record.squeeze[k]);
    if (std::isnan(record.f_i[k])) continue;
    f_min = std::min(f_min, record.f_i[k]);
    f_max = std::max(f_max, record.f_i[k]);
    err = std::max(err, std::abs(record.f_i[k] - record.squeeze[k]));
  }
  const long ok = options.samples - record.failed;
  std::printf("controller: opt (warm start, fallback none), 2 arms, %ld samples at 1 kHz%s\n",
              options.samples, options.paced ? "" : " (unpaced)");
  std::printf("samples: %ld ok, %ld failed\n", ok, record.failed);
  std::printf("F_I range: [%.6f, %.6f] N (commanded squeeze [%.6f, %.6f] N)\n", f_min, f_max, s_min,
              s_max);
  std::printf("F_I error max: %.3g N = %.3g of the squeeze (|F_I - squeeze|; the known answer)\n",
              err, err / s_max);
  std::printf("T_I max: %.3g N m = %.3g of the twist (the known answer is 0)\n", record.t_i_max,
              record.t_i_max / kTwistMaxNm);
  std::printf("iterations: mean %.2f, max %d\n",
              ok > 0 ? static_cast<double>(record.iterations) / static_cast<double>(ok) : 0.0,
              record.iterations_max);
  std::printf("solve time per sample: median %.2f us, p99 %.2f us, max %.2f us\n",
              Percentile(record.solve_us, 0.5), Percentile(record.solve_us, 0.99),
              *std::max_element(record.solve_us.begin(), record.solve_us.end()));
  std::printf("heap allocations: %zu while preparing, %zu in the loop\n",
              record.preparation_allocations, record.loop_allocations);
  if (options.paced) {
    std::printf("deadline overruns: %ld of %ld ticks\n", record.overruns, options.samples);
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--samples") == 0 && i + 1 < argc) {
      options.samples = std::strtol(argv[++i], nullptr, 10);
    } else if (std::strcmp(argv[i], "--unpaced") == 0) {
      options.paced = false;
    } else {
      std::fprintf(stderr, "usage: controller [--samples N] [--unpaced]\n");
      return 2;
    }
  }
  if (options.samples < 1) {
    std::fprintf(stderr, "controller: --samples must be at least 1\n");
    return 2;
  }

  // --- Preparation: everything that may allocate. -------------------------------------------
  const std::size_t allocations_at_start = HeapAllocations();
  // fallback = none: a sample the ipm cannot certify is reported failed instead of handed to
  // Ipopt, which allocates and takes milliseconds.
  wb::ParamValues params;
  params["fallback"] = wb::SourcedValue{std::string("none"), "", 0, 0};
  const std::unique_ptr<wb::Method> opt = wb::CreateMethod(wb::BuiltinMethods(), "opt", params);
  opt->SetWarmStart(true);
  opt->Prepare(2);
  wb::Problem problem;
  problem.Resize(2);
  problem.r.col(0) = wb::Vector3d(0.0, -kHalfDistanceM, 0.0);
  problem.r.col(1) = wb::Vector3d(0.0, kHalfDistanceM, 0.0);
  wb::Decomposition result;
  result.Resize(2);
  Record record;
  const auto n = static_cast<std::size_t>(options.samples);
  record.solve_us.resize(n);
  record.f_i.resize(n);
  record.squeeze.resize(n);

  // --- The loop: no allocation, no output. --------------------------------------------------
  const std::size_t allocations_before = HeapAllocations();
  record.preparation_allocations = allocations_before - allocations_at_start;
  RunLoop(*opt, problem, result, options.paced, &record);
  record.loop_allocations = HeapAllocations() - allocations_before;

  PrintSummary(options, record);
  return record.failed == 0 ? 0 : 1;
}
