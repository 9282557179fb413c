/// \file
/// Sweeps opt's ipm (fallback off) over a file of scene problems (opt_scene_export's format):
///   opt_scene_sweep FILE [--per-sample] [--warm-margin T] [--warm-blend B]
///                   [--expect-warm-mean X] [--expect-warm-max N]
/// solves every sample cold (a fresh solver) and then the samples in order warm-started from
/// the previous one, as `bench run` does along a time series, and prints per label the failures,
/// the iterations (mean, max) cold and warm, and Σ J; with --per-sample one line per sample:
///   label sample cold_ok cold_it cold_pres cold_dres cold_gap warm_ok warm_it J_cold J_warm cert
/// (cert: the larger certificate violation of both answers, relative to σ). The warm statistics
/// leave out each label's first sample, which has no previous solution (its iterations are
/// printed as `first`). With --expect-warm-mean / --expect-warm-max it exits 1 when a label's
/// warm mean or maximum exceeds them or any solve failed (a test of the warm start on real
/// series).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "framework/core/measures.hpp"
#include "methods/optimization/opt_method.hpp"
#include "methods/optimization/plausible_problem.hpp"

namespace {
struct Sample {
  std::string label;
  long index = 0;
  wb::Problem p;
};
struct Stats {
  int count = 0, cold_failed = 0, warm_failed = 0, cold_max = 0, warm_max = 0, first = 0;
  long cold_total = 0, warm_total = 0;
  double cost = 0.0, cert = 0.0;
};
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: opt_scene_sweep FILE [--per-sample] [--warm-margin T] [--warm-blend B] "
                 "[--expect-warm-mean X] [--expect-warm-max N]\n");
    return 2;
  }
  bool per_sample = false;
  double expect_warm_mean = -1.0;
  int expect_warm_max = -1;
  wb::OptMethod::Params params;
  for (int k = 2; k < argc; ++k) {
    if (std::strcmp(argv[k], "--per-sample") == 0) {
      per_sample = true;
    } else if (std::strcmp(argv[k], "--warm-margin") == 0 && k + 1 < argc) {
      params.warm_margin = std::atof(argv[++k]);
    } else if (std::strcmp(argv[k], "--warm-blend") == 0 && k + 1 < argc) {
      params.warm_blend = std::atof(argv[++k]);
    } else if (std::strcmp(argv[k], "--expect-warm-mean") == 0 && k + 1 < argc) {
      expect_warm_mean = std::atof(argv[++k]);
    } else if (std::strcmp(argv[k], "--expect-warm-max") == 0 && k + 1 < argc) {
      expect_warm_max = std::atoi(argv[++k]);
    } else {
      std::fprintf(stderr, "unknown argument '%s'\n", argv[k]);
      return 2;
    }
  }
  std::ifstream in(argv[1]);
  std::vector<Sample> samples;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream f(line);
    Sample s;
    long n = 0;
    if (!(f >> s.label >> s.index >> n) || n < 1) return 2;
    s.p.Resize(n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (int r = 0; r < 3; ++r) f >> s.p.r(r, i);
    for (Eigen::Index i = 0; i < n; ++i)
      for (int r = 0; r < 6; ++r) f >> s.p.h(r, i);
    samples.push_back(s);
  }
  params.s = 0;
  params.w = 0.5;
  params.fallback = "none";
  std::map<std::string, Stats> stats;
  std::vector<std::string> order;
  wb::OptMethod warm_method(params);
  warm_method.SetWarmStart(true);
  std::string last_label;
  for (const Sample& s : samples) {
    if (!stats.count(s.label)) order.push_back(s.label);
    Stats& st = stats[s.label];
    if (s.label != last_label) warm_method.SetWarmStart(false), warm_method.SetWarmStart(true);
    last_label = s.label;
    wb::OptMethod cold_method(params);
    wb::Decomposition dc, dw;
    const bool cok = cold_method.Decompose(s.p, &dc) == wb::Status::kOk;
    const bool wok = warm_method.Decompose(s.p, &dw) == wb::Status::kOk;
    const double sigma = wb::WrenchScale(s.p.r, s.p.h);
    const wb::CostWeights cw{0, 0.5};
    const double jc = cok ? wb::Cost(s.p.r, dc.h_M, cw) : NAN;
    const double jw = wok ? wb::Cost(s.p.r, dw.h_M, cw) : NAN;
    double cert = 0.0;
    if (cok) cert = std::max(cert, wb::CertificateViolation(s.p.r, s.p.h, dc.h_M) / sigma);
    if (wok) cert = std::max(cert, wb::CertificateViolation(s.p.r, s.p.h, dw.h_M) / sigma);
    const bool first = st.count == 0;
    ++st.count;
    st.cold_failed += !cok;
    st.warm_failed += !wok;
    st.cold_total += dc.iterations;
    st.cold_max = std::max(st.cold_max, dc.iterations);
    if (first) {
      st.first = dw.iterations;
    } else {
      st.warm_total += dw.iterations;
      st.warm_max = std::max(st.warm_max, dw.iterations);
    }
    if (cok) st.cost += jc;
    st.cert = std::max(st.cert, cert);
    if (per_sample) {
      std::printf("%s %ld %d %d %.3g %.3g %.3g %d %d %.17g %.17g %.3g\n", s.label.c_str(), s.index,
                  cok, dc.iterations, dc.primal_residual, dc.dual_residual, dc.duality_gap, wok,
                  dw.iterations, jc, jw, cert);
    }
  }
  int status = 0;
  for (const std::string& l : order) {
    const Stats& st = stats[l];
    const double warm_mean =
        st.count > 1 ? static_cast<double>(st.warm_total) / (st.count - 1) : 0.0;
    std::printf(
        "%s: %d samples; cold failed %d, iterations mean %.2f max %d; warm failed %d, mean %.2f "
        "max %d (first %d); sum J(cold ok) %.15g; worst certificate %.2g sigma\n",
        l.c_str(), st.count, st.cold_failed, static_cast<double>(st.cold_total) / st.count,
        st.cold_max, st.warm_failed, warm_mean, st.warm_max, st.first, st.cost, st.cert);
    if (expect_warm_mean < 0.0 && expect_warm_max < 0) continue;
    if (st.cold_failed > 0 || st.warm_failed > 0) {
      std::printf("FAIL %s: %d cold and %d warm solves failed\n", l.c_str(), st.cold_failed,
                  st.warm_failed);
      status = 1;
    }
    if (expect_warm_mean >= 0.0 && warm_mean > expect_warm_mean) {
      std::printf("FAIL %s: warm iterations mean %.2f, expected at most %.2f\n", l.c_str(),
                  warm_mean, expect_warm_mean);
      status = 1;
    }
    if (expect_warm_max >= 0 && st.warm_max > expect_warm_max) {
      std::printf("FAIL %s: warm iterations max %d, expected at most %d\n", l.c_str(), st.warm_max,
                  expect_warm_max);
      status = 1;
    }
  }
  return status;
}
