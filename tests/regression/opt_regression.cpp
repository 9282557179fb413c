/// \file
/// Regression driver of opt's ipm backend [Donner2018 eq. 17–21] with the Ipopt fallback off:
/// 1856 seeded instances and the scene samples of --scenes FILE, each solved cold and then warm
/// (the same instance with h scaled by 1 + 1e-3, warm-started from the cold answer), compared
/// against a stored baseline.
///
/// Families (all seeds fixed, so the instances are the same on every machine):
///  - 256 planar two-effector problems (testing::PlanarTwoEffectorProblems, seed 20181017) at
///    s = 0, w = 0.999999, the badly scaled near-pTtTC cost;
///  - 1600 mixed-magnitude instances (testing::RandomInstance, seed 20261217: exact zeros,
///    0.01–100 N) cycling through n = 2…10, s ∈ {0, 1}, w ∈ {0.001, 0.5, 0.999, 0.999999};
///  - scene families (scene_problems.txt, written by opt_scene_export): samples of the shipped
///    studies' scenes at the studies' s = 0, w = 0.5, one family per label. The
///    cooperative_arms samples are the hard ones: the four arms push nearly the same force
///    (internal forces of 1e-6–1e-3 of the load), so the four balls (19) are active with nearly
///    parallel normals and their optimal multipliers are of order 1/angle between them.
///
/// Prints, for the cold and the warm solves: status counts, total and mean iterations,
/// percentiles of the reported duality gap, and Σ J(h_M). With --baseline FILE it compares
/// every instance with the stored one and exits 1 on
///  - a new failure (the baseline was ok, the solve is not), or
///  - a cost regression: J_new − J_base > 1e-9 max(J_base, σ) (σ = largest applied norm).
///    Both answers are minima of one convex problem, J* is unique, and the ipm's answers on
///    these families stop at relative gaps of ~1e-13 (median), so two correct solver versions
///    differ by ~1e-13; 1e-9 leaves four orders of magnitude for rounding differences between
///    CPUs (the packed kernels are built for three x86-64 levels) and still flags any answer
///    that stopped early at the 1e-8 acceptable level or off the optimum.
///  - for a scene family, more cold or warm iterations in total than the baseline's by more
///    than 10 % (the scene families exist to keep the solver's iteration counts on real data;
///    the margin covers rounding differences between CPUs, which change a count by one here
///    and there).
/// The synthetic families' iteration counts are compared and printed, not judged (a change may
/// trade iterations for robustness). With --write FILE it stores the current results as the
/// new baseline.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "framework/core/measures.hpp"
#include "methods/optimization/opt_method.hpp"
#include "tests/support/canonical_problems.hpp"

namespace {

using wb::Decomposition;
using wb::OptMethod;
using wb::Problem;
using wb::Status;

struct Instance {
  Problem p;
  int s = 0;
  double w = 0.5;
  std::string family;  // scene family label; empty for the synthetic families
};

struct Outcome {
  bool ok = false;
  int iterations = 0;
  double cost = 0.0;
  double gap = 0.0;
};

struct Row {
  Outcome cold, warm;
};

// Appends the problem lines of `path` (LABEL SAMPLE n r h, see opt_scene_export.cpp) as
// instances at s = 0, w = 0.5; returns false when the file cannot be read.
bool ReadScenes(const std::string& path, std::vector<Instance>* out) {
  std::ifstream in(path);
  if (!in) return false;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    Instance c;
    long sample = 0, n = 0;
    if (!(fields >> c.family >> sample >> n) || n < 1) return false;
    c.p.Resize(n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (int r = 0; r < 3; ++r) fields >> c.p.r(r, i);
    for (Eigen::Index i = 0; i < n; ++i)
      for (int r = 0; r < 6; ++r) fields >> c.p.h(r, i);
    if (!fields) return false;
    out->push_back(c);
  }
  return true;
}

std::vector<Instance> Instances() {
  std::vector<Instance> out;
  for (const Problem& p : wb::testing::PlanarTwoEffectorProblems(20181017, 256)) {
    out.push_back({p, 0, 0.999999, ""});
  }
  std::mt19937_64 rng(20261217);
  for (int k = 0; k < 1600; ++k) {
    const int n = 2 + k % 9;
    const int s = (k / 9) % 2;
    const double w = std::array<double, 4>{0.001, 0.5, 0.999, 0.999999}[(k / 18) % 4];
    out.push_back({wb::testing::RandomInstance(rng, n), s, w, ""});
  }
  return out;
}

double Sigma(const Problem& p) {
  double sigma = 0.0;
  for (Eigen::Index i = 0; i < p.n(); ++i) {
    const wb::Vector3d f = p.h.col(i).head<3>();
    sigma = std::max({sigma, f.norm(), p.h.col(i).tail<3>().norm(), p.r.col(i).cross(f).norm()});
  }
  return sigma;
}

Outcome Solve(OptMethod& m, const Problem& p, const Instance& c) {
  Decomposition d;
  Outcome o;
  o.ok = m.Decompose(p, &d) == Status::kOk;
  o.iterations = d.iterations;
  o.cost = o.ok ? wb::Cost(p.r, d.h_M, wb::CostWeights{c.s, c.w}) : 0.0;
  o.gap = d.duality_gap;
  return o;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, rank == 0 ? 0 : rank - 1)];
}

void Summarise(const char* what, const std::vector<Row>& rows, bool warm) {
  int ok = 0, iterations = 0;
  double cost = 0.0;
  std::vector<double> gaps;
  for (const Row& r : rows) {
    const Outcome& o = warm ? r.warm : r.cold;
    ok += o.ok;
    iterations += o.iterations;
    if (o.ok) {
      cost += o.cost;
      if (o.iterations > 0) gaps.push_back(o.gap);
    }
  }
  std::printf(
      "%s: ok %d failed %d; iterations %d (mean %.3f); gap median %.2g p90 %.2g p99 %.2g max "
      "%.2g; sum J %.12g\n",
      what, ok, static_cast<int>(rows.size()) - ok, iterations,
      static_cast<double>(iterations) / static_cast<double>(rows.size()), Percentile(gaps, 0.5),
      Percentile(gaps, 0.9), Percentile(gaps, 0.99), Percentile(gaps, 1.0), cost);
}

bool WriteBaseline(const std::string& path, const std::vector<Row>& rows) {
  std::ofstream out(path);
  if (!out) return false;
  out << "# opt ipm regression baseline (tests/regression/opt_regression.cpp): per instance\n"
         "# cold_ok cold_iterations cold_J warm_ok warm_iterations warm_J\n";
  char buf[160];
  for (const Row& r : rows) {
    std::snprintf(buf, sizeof buf, "%d %d %.17g %d %d %.17g\n", r.cold.ok ? 1 : 0,
                  r.cold.iterations, r.cold.cost, r.warm.ok ? 1 : 0, r.warm.iterations,
                  r.warm.cost);
    out << buf;
  }
  return static_cast<bool>(out);
}

bool ReadBaseline(const std::string& path, std::vector<Row>* rows) {
  std::ifstream in(path);
  if (!in) return false;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    Row r;
    int cold_ok = 0, warm_ok = 0;
    if (!(fields >> cold_ok >> r.cold.iterations >> r.cold.cost >> warm_ok >> r.warm.iterations >>
          r.warm.cost)) {
      return false;
    }
    r.cold.ok = cold_ok != 0;
    r.warm.ok = warm_ok != 0;
    rows->push_back(r);
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string baseline, write, scenes;
  for (int k = 1; k < argc; ++k) {
    if (std::strcmp(argv[k], "--baseline") == 0 && k + 1 < argc) {
      baseline = argv[++k];
    } else if (std::strcmp(argv[k], "--scenes") == 0 && k + 1 < argc) {
      scenes = argv[++k];
    } else if (std::strcmp(argv[k], "--write") == 0 && k + 1 < argc) {
      write = argv[++k];
    } else {
      std::fprintf(stderr,
                   "usage: opt_regression [--scenes FILE] [--baseline FILE] [--write FILE]\n");
      return 2;
    }
  }
  std::vector<Instance> instances = Instances();
  const std::size_t synthetic = instances.size();
  if (!scenes.empty() && !ReadScenes(scenes, &instances)) {
    std::fprintf(stderr, "cannot read %s as scene problems\n", scenes.c_str());
    return 2;
  }
  std::vector<std::string> families;
  for (std::size_t k = synthetic; k < instances.size(); ++k) {
    if (std::find(families.begin(), families.end(), instances[k].family) == families.end()) {
      families.push_back(instances[k].family);
    }
  }
  std::vector<Row> rows;
  rows.reserve(instances.size());
  for (const Instance& c : instances) {
    OptMethod::Params params;
    params.s = c.s;
    params.w = c.w;
    params.fallback = "none";
    OptMethod m(params);
    m.SetWarmStart(true);
    Row r;
    r.cold = Solve(m, c.p, c);  // no previous solution: a cold start
    Problem drifted = c.p;
    drifted.h *= 1.0 + 1e-3;
    r.warm = Solve(m, drifted, c);
    rows.push_back(r);
  }
  std::printf(
      "opt ipm regression: %zu instances (256 planar n = 2, 1600 mixed, %zu scene samples), "
      "fallback none\n",
      rows.size(), rows.size() - synthetic);
  const std::vector<Row> synthetic_rows(rows.begin(), rows.begin() + static_cast<long>(synthetic));
  Summarise("cold", synthetic_rows, false);
  Summarise("warm", synthetic_rows, true);
  for (const std::string& family : families) {
    std::vector<Row> family_rows;
    for (std::size_t k = synthetic; k < rows.size(); ++k) {
      if (instances[k].family == family) family_rows.push_back(rows[k]);
    }
    for (const bool warm : {false, true}) {
      int max_iterations = 0;
      for (const Row& r : family_rows) {
        max_iterations = std::max(max_iterations, (warm ? r.warm : r.cold).iterations);
      }
      const std::string what = family + (warm ? " warm" : " cold");
      std::printf("[max iterations %d] ", max_iterations);
      Summarise(what.c_str(), family_rows, warm);
    }
  }

  int status = 0;
  if (!write.empty()) {
    if (!WriteBaseline(write, rows)) {
      std::fprintf(stderr, "cannot write %s\n", write.c_str());
      return 2;
    }
    std::printf("baseline written to %s\n", write.c_str());
  }
  if (!baseline.empty()) {
    std::vector<Row> base;
    if (!ReadBaseline(baseline, &base) || base.size() != rows.size()) {
      std::fprintf(stderr, "cannot read %s as a baseline of %zu instances\n", baseline.c_str(),
                   rows.size());
      return 2;
    }
    int new_failures = 0, regressions = 0, fixed = 0;
    long long base_iterations[2] = {0, 0}, iterations[2] = {0, 0};
    // Per scene family: iterations [cold, warm] now and in the baseline.
    std::vector<std::array<long long, 4>> family_iterations(families.size(), {0, 0, 0, 0});
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const double sigma = Sigma(instances[k].p);
      for (int warm = 0; warm < 2; ++warm) {
        const Outcome& o = warm ? rows[k].warm : rows[k].cold;
        const Outcome& b = warm ? base[k].warm : base[k].cold;
        // The warm instance is h · (1 + 1e-3): its σ scales alike.
        const double scale = std::max(b.cost, sigma * (warm ? 1.0 + 1e-3 : 1.0));
        if (k < synthetic) {
          base_iterations[warm] += b.iterations;
          iterations[warm] += o.iterations;
        } else {
          const auto f = static_cast<std::size_t>(
              std::find(families.begin(), families.end(), instances[k].family) - families.begin());
          family_iterations[f][warm] += o.iterations;
          family_iterations[f][2 + warm] += b.iterations;
        }
        const char* which = warm ? "warm" : "cold";
        if (b.ok && !o.ok) {
          ++new_failures;
          std::printf("instance %zu %s: new failure\n", k, which);
        } else if (!b.ok && o.ok) {
          ++fixed;
        } else if (b.ok && o.ok && o.cost - b.cost > 1e-9 * scale) {
          ++regressions;
          std::printf("instance %zu %s: J %.17g, baseline %.17g (+%.3g relative; gap %.2g)\n", k,
                      which, o.cost, b.cost, (o.cost - b.cost) / scale, o.gap);
        }
      }
    }
    std::printf(
        "against %s: %d new failures, %d cost regressions (> 1e-9 max(J, sigma)), %d fixed; "
        "iterations cold %lld -> %lld, warm %lld -> %lld\n",
        baseline.c_str(), new_failures, regressions, fixed, base_iterations[0], iterations[0],
        base_iterations[1], iterations[1]);
    int slower = 0;
    for (std::size_t f = 0; f < families.size(); ++f) {
      for (int warm = 0; warm < 2; ++warm) {
        const long long now = family_iterations[f][warm], was = family_iterations[f][2 + warm];
        const bool worse = static_cast<double>(now) > 1.1 * static_cast<double>(was);
        slower += worse;
        std::printf("%s %s: iterations %lld, baseline %lld%s\n", families[f].c_str(),
                    warm ? "warm" : "cold", now, was, worse ? " (more than 10 % above)" : "");
      }
    }
    if (new_failures > 0 || regressions > 0 || slower > 0) status = 1;
  }
  return status;
}
