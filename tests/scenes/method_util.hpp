#pragma once
/// \file
/// Running catalogue methods over recorded scene samples.

#include <string>
#include <vector>

#include "framework/catalog.hpp"
#include "framework/core/measures.hpp"
#include "framework/scene.hpp"

namespace wb::testing {

/// F_I, T_I that method `id` reports on each sample (MethodDisagreement: its own where it
/// defines them); a non-ok status is a test failure.
std::vector<Disagreement> RunMethod(const std::string& id, const std::vector<Sample>& samples,
                                    const ParamValues& params = {});

/// The internal wrench h_I that method `id` reports on each sample; a non-ok status is a test
/// failure.
std::vector<Wrenches> RunMethodInternal(const std::string& id, const std::vector<Sample>& samples,
                                        const ParamValues& params = {});

/// True when `id` is in the built-in method catalogue and available.
bool MethodAvailable(const std::string& id);

/// Skips the current test when method `id` is not (yet) in the catalogue.
#define WB_SKIP_UNLESS_METHOD(id)                                                     \
  do {                                                                                \
    if (!::wb::testing::MethodAvailable(id)) {                                        \
      GTEST_SKIP() << "method '" << (id) << "' is not in the built-in catalogue yet"; \
    }                                                                                 \
  } while (false)

/// Max over samples of |method − truth| / max(1, wrench magnitude) for F_I and T_I.
double MaxRelativeTruthError(const std::vector<Sample>& samples,
                             const std::vector<Disagreement>& result);

}  // namespace wb::testing
