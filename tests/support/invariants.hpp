#pragma once
/// \file
/// Invariant checkers for decompositions (ARCHITECTURE.md "Tests").

#include <gtest/gtest.h>

#include "framework/core/decomposition.hpp"
#include "framework/core/problem.hpp"

namespace wb::testing {

/// Relative tolerance of the linear invariants: every method computes h_M with O(n) flops of
/// well-conditioned 6 × 6 solves, so errors stay within a few hundred ulps of the wrench scale.
inline constexpr double kInvariantTolerance = 1e-9;

/// Checks G h_M = G h, G h_I = 0 and h_M + h_I = h to `tol` relative to the wrench scale.
::testing::AssertionResult SatisfiesDecompositionInvariants(const Problem& p,
                                                            const Decomposition& d,
                                                            double tol = kInvariantTolerance);

/// Max |a − b| over all entries, relative to max(1, scale).
double RelativeDifference(const Wrenches& a, const Wrenches& b, double scale);

/// Scale of a problem's wrenches: max |h| entry plus max lever × force.
double WrenchScale(const Problem& p);

}  // namespace wb::testing
