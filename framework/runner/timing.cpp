#include "framework/runner/timing.hpp"

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <random>

#include "framework/core/error.hpp"

namespace wb {
namespace {

/// A random grasp with everything every method may need: positions in a 1 m cube,
/// forces ~ N(0, 10 N), torques ~ N(0, 1 N m), masses 1–5 kg, diagonal rotational inertias,
/// commanded accelerations and an object twist.
Problem RandomTimingProblem(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> position(-0.5, 0.5);
  std::normal_distribution<double> force(0.0, 10.0);
  std::normal_distribution<double> torque(0.0, 1.0);
  std::uniform_real_distribution<double> mass(1.0, 5.0);
  Problem p;
  p.Resize(n);
  p.mass.resize(n);
  p.rotational_inertia.setZero(3, 3 * n);
  p.commanded_acceleration.setZero(6, n);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      p.r(k, i) = position(rng);
      p.h(k, i) = force(rng);
      p.h(k + 3, i) = torque(rng);
      p.commanded_acceleration(k, i) = torque(rng);
      p.commanded_acceleration(k + 3, i) = torque(rng);
      p.rotational_inertia(k, 3 * i + k) = 0.1 * mass(rng);
    }
    p.mass(i) = mass(rng);
  }
  p.has_twist = true;
  for (int k = 0; k < 3; ++k) {
    p.linear_velocity(k) = torque(rng);
    p.angular_velocity(k) = torque(rng);
  }
  return p;
}

/// Forwards to Google Benchmark's own reporter and keeps the runs.
class RecordingReporter final : public benchmark::BenchmarkReporter {
 public:
  explicit RecordingReporter(std::unique_ptr<benchmark::BenchmarkReporter> inner)
      : inner_(std::move(inner)) {}
  bool ReportContext(const Context& context) override { return inner_->ReportContext(context); }
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs) runs_.push_back(r);
    inner_->ReportRuns(runs);
  }
  void Finalize() override { inner_->Finalize(); }
  const std::vector<Run>& runs() const { return runs_; }

 private:
  std::unique_ptr<benchmark::BenchmarkReporter> inner_;
  std::vector<Run> runs_;
};

/// True for Google Benchmark's spellings of a true flag value ("true", "yes", "on", "1", any
/// case), as in its own flag parsing.
bool IsTruthy(std::string value) {
  for (char& c : value) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return value == "true" || value == "yes" || value == "on" || value == "1" || value == "t" ||
         value == "y";
}

/// The console reporter's options as Google Benchmark chooses them for its default reporter:
/// colour as `--benchmark_color` says (`auto`, the default: only when standard output is a
/// terminal that is not "dumb", so a redirected file gets no escape codes), a tabular layout
/// only with `--benchmark_counters_tabular`. A reporter passed to RunSpecifiedBenchmarks does
/// not read these flags itself.
benchmark::ConsoleReporter::OutputOptions ConsoleOptions(const std::vector<std::string>& args) {
  std::string color = "auto";
  bool tabular = false;
  for (const auto& a : args) {
    if (a == "--benchmark_color") color = "true";
    if (a.rfind("--benchmark_color=", 0) == 0) color = a.substr(18);
    if (a == "--benchmark_counters_tabular") tabular = true;
    if (a.rfind("--benchmark_counters_tabular=", 0) == 0) tabular = IsTruthy(a.substr(29));
  }
  bool use_color = false;
  if (color == "auto") {
    const char* term = std::getenv("TERM");
    use_color = isatty(fileno(stdout)) != 0 && term != nullptr && *term != '\0' &&
                std::string(term) != "dumb";
  } else {
    use_color = IsTruthy(color);
  }
  int options = benchmark::ConsoleReporter::OO_None;
  if (use_color) options |= benchmark::ConsoleReporter::OO_Color;
  if (tabular) options |= benchmark::ConsoleReporter::OO_Tabular;
  return static_cast<benchmark::ConsoleReporter::OutputOptions>(options);
}

/// The methods to time: `--methods` (each unknown, unavailable or parameter-needing one is an
/// issue), or every available method that needs no parameters.
std::vector<const MethodEntry*> TimedMethods(const MethodCatalog& catalog,
                                             const TimingOptions& options, IssueCollector* issues) {
  std::vector<const MethodEntry*> entries;
  if (options.methods.empty()) {
    for (const auto& e : catalog) {
      if (e.available && !e.needs_params) entries.push_back(&e);
    }
    return entries;
  }
  for (const auto& id : options.methods) {
    const MethodEntry* e = FindMethod(catalog, id);
    if (e == nullptr) {
      std::string known;
      for (const auto& k : catalog) known += (known.empty() ? "" : ", ") + k.info.id;
      issues->Add("--methods", "unknown method '" + id + "'", "known: " + known);
    } else if (!e->available) {
      issues->Add("--methods", "method '" + id + "' is not available", e->unavailable_reason);
    } else if (e->needs_params) {
      issues->Add("--methods",
                  "method '" + id + "' needs parameters, which bench timing cannot give",
                  "time it with bench run: its solve_ns_* are round trips");
    } else {
      entries.push_back(e);
    }
  }
  return entries;
}

/// Hands the `--benchmark_*` flags to Google Benchmark, which parses its own; anything else,
/// and an unknown `--benchmark_format`, is an issue. `args` keeps the strings Google Benchmark
/// points into. Returns the format (console, json, csv).
std::string InitializeBenchmark(const TimingOptions& options, std::vector<std::string>* args,
                                IssueCollector* issues) {
  *args = {"bench timing"};
  std::string format = "console";
  for (const auto& a : options.benchmark_args) {
    args->push_back(a);
    if (a.rfind("--benchmark_format=", 0) == 0) format = a.substr(19);
  }
  std::vector<char*> argv;
  for (auto& a : *args) argv.push_back(a.data());
  argv.push_back(nullptr);
  int argc = static_cast<int>(args->size());
  benchmark::Initialize(&argc, argv.data());
  for (int k = 1; k < argc; ++k) {
    issues->Add("bench timing", std::string("unrecognised argument '") + argv[k] + "'",
                "bench timing takes --methods, --n, --seed, --db and --benchmark_* flags");
  }
  if (format != "console" && format != "json" && format != "csv") {
    issues->Add("--benchmark_format", "unknown format '" + format + "'", "console, json or csv");
  }
  return format;
}

/// Registers one benchmark per method and n: a cold solve per iteration, cycling through the
/// same seeded problems for every method, after Prepare(n) and one untimed solve. Returns each
/// benchmark's (method, n) by name.
std::map<std::string, std::pair<std::string, int>> RegisterTimings(
    const std::vector<const MethodEntry*>& entries, const TimingOptions& options) {
  std::map<std::string, std::pair<std::string, int>> names;  // benchmark → (method, n)
  for (const MethodEntry* e : entries) {
    for (int n : options.n) {
      // The same seeded problems for every method.
      std::mt19937_64 rng(options.seed + static_cast<std::uint64_t>(n));
      auto problems = std::make_shared<std::vector<Problem>>();
      for (int k = 0; k < std::max(1, options.problems); ++k) {
        problems->push_back(RandomTimingProblem(rng, n));
      }
      const std::string name = e->info.id + "/n:" + std::to_string(n);
      names[name] = {e->info.id, n};
      benchmark::RegisterBenchmark(name.c_str(), [e, n, problems](benchmark::State& state) {
        const Capabilities& caps = e->info.capabilities;
        if (n < caps.min_effectors || n > caps.max_effectors) {
          state.SkipWithError("n outside the method's effector range");
          return;
        }
        std::unique_ptr<Method> method = e->create({}, "");
        method->SetWarmStart(false);
        Decomposition d;
        d.Resize(n);
        method->Prepare(n);
        if (method->Decompose(problems->front(), &d) != Status::kOk) {
          state.SkipWithError(("not ok: " + d.message).c_str());
          return;
        }
        std::size_t k = 0;
        for (auto _ : state) {
          method->Decompose((*problems)[k], &d);
          benchmark::DoNotOptimize(d.h_M.data());
          benchmark::ClobberMemory();
          k = k + 1 == problems->size() ? 0 : k + 1;
        }
        state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
      });
    }
  }
  return names;
}

/// Google Benchmark's reporter for `format`.
std::unique_ptr<benchmark::BenchmarkReporter> MakeReporter(const std::string& format,
                                                           const TimingOptions& options) {
  if (format == "json") return std::make_unique<benchmark::JSONReporter>();
  if (format == "csv") {
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"  // still Google Benchmark's csv format
    return std::make_unique<benchmark::CSVReporter>();
#pragma GCC diagnostic pop
  }
  return std::make_unique<benchmark::ConsoleReporter>(ConsoleOptions(options.benchmark_args));
}

/// The timing rows of the runs that completed, with the build's provenance.
std::vector<TimingRecord> TimingRecords(
    const std::vector<benchmark::BenchmarkReporter::Run>& runs,
    const std::map<std::string, std::pair<std::string, int>>& names, const TimingOptions& options) {
  std::vector<TimingRecord> records;
  const std::string now = UtcNow();
  for (const auto& run : runs) {
    if (run.error_occurred) continue;
    const auto it = names.find(run.run_name.function_name);
    if (it == names.end()) continue;
    TimingRecord r;
    r.benchmark = run.benchmark_name();
    r.method = it->second.first;
    r.n = it->second.second;
    r.aggregate =
        run.run_type == benchmark::BenchmarkReporter::Run::RT_Aggregate ? run.aggregate_name : "";
    r.iterations = static_cast<std::int64_t>(run.iterations);
    const double to_ns = 1e9 / benchmark::GetTimeUnitMultiplier(run.time_unit);
    r.real_time_ns = run.GetAdjustedRealTime() * to_ns;
    r.cpu_time_ns = run.GetAdjustedCPUTime() * to_ns;
    r.git_commit = options.build.git_commit;
    r.code_version = options.build.code_version();
    r.build_type = options.build.build_type;
    r.compiler = options.build.compiler;
    r.host = options.build.host;
    r.recorded_at = now;
    records.push_back(std::move(r));
  }
  return records;
}

}  // namespace

std::vector<TimingRecord> RunTimingBenchmarks(const MethodCatalog& catalog,
                                              const TimingOptions& options) {
  IssueCollector issues;
  const std::vector<const MethodEntry*> entries = TimedMethods(catalog, options, &issues);
  for (int n : options.n) {
    if (n < 1) issues.Add("--n", "effector counts are >= 1, got " + std::to_string(n));
  }
  std::vector<std::string> args;
  const std::string format = InitializeBenchmark(options, &args, &issues);
  issues.ThrowIfAny();

  const auto names = RegisterTimings(entries, options);
  RecordingReporter reporter(MakeReporter(format, options));
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return TimingRecords(reporter.runs(), names, options);
}

}  // namespace wb
