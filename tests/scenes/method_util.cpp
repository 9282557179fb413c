/// \file
/// Method helpers for the scene tests (see method_util.hpp).

#include "tests/scenes/method_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tests/scenes/scene_test_util.hpp"

namespace wb::testing {

namespace {

/// Decomposes every sample with method `id` and collects `pick(sample, decomposition)`; a
/// non-ok status is a test failure.
template <class T, class Pick>
std::vector<T> Collect(const std::string& id, const std::vector<Sample>& samples,
                       const ParamValues& params, Pick pick) {
  std::unique_ptr<Method> m = CreateMethod(BuiltinMethods(), id, params);
  std::vector<T> out;
  out.reserve(samples.size());
  Decomposition d;
  for (const Sample& s : samples) {
    d.status = Status::kOk;
    const Status st = m->Decompose(s.problem, &d);
    EXPECT_EQ(st, Status::kOk) << id << " at t = " << s.time_s << ": " << d.message;
    out.push_back(pick(s, d));
  }
  return out;
}

}  // namespace

std::vector<Disagreement> RunMethod(const std::string& id, const std::vector<Sample>& samples,
                                    const ParamValues& params) {
  return Collect<Disagreement>(id, samples, params, [](const Sample& s, const Decomposition& d) {
    return MethodDisagreement(s.problem.r, d);
  });
}

std::vector<Wrenches> RunMethodInternal(const std::string& id, const std::vector<Sample>& samples,
                                        const ParamValues& params) {
  return Collect<Wrenches>(id, samples, params,
                           [](const Sample&, const Decomposition& d) { return d.h_I; });
}

bool MethodAvailable(const std::string& id) {
  const MethodEntry* e = FindMethod(BuiltinMethods(), id);
  return e != nullptr && e->available;
}

double MaxRelativeTruthError(const std::vector<Sample>& samples,
                             const std::vector<Disagreement>& result) {
  double worst = 0.0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const double scale = std::max(1.0, WrenchMagnitude(samples[k].problem));
    worst = std::max(worst, std::abs(result[k].F_I - samples[k].F_I_truth) / scale);
    worst = std::max(worst, std::abs(result[k].T_I - samples[k].T_I_truth) / scale);
  }
  return worst;
}

}  // namespace wb::testing
