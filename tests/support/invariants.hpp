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

/// Checks G h_M = G h, G h_I = 0 and h_M + h_I = h with each residual relative to the magnitudes
/// of the terms it sums, with no floor, so that the check is as strict at 1e-12 N as at 1e9 N:
/// the force rows against Σ (‖f_i‖ + ‖f_M,i‖), the torque rows against
/// Σ (‖r_i‖ (‖f_i‖ + ‖f_M,i‖) + ‖t_i‖ + ‖t_M,i‖), each effector's sum h_M,i + h_I,i − h_i against
/// ‖h_i‖∞ + ‖h_M,i‖∞. A rounding error of a floating-point sum is bounded by these magnitudes
/// times a multiple of the unit round-off, whatever the units; an all-zero problem must give
/// exactly zero residuals. `other_terms` (6 × n, optional) are wrenches other than h that the
/// method computes h_I from (erhart_hirche: M_i (ẍ_i^x − c_i)); their magnitudes enter the force
/// and torque scales like those of h.
::testing::AssertionResult SatisfiesRelativeDecompositionInvariants(
    const Problem& p, const Decomposition& d, double tol = kInvariantTolerance,
    const Wrenches* other_terms = nullptr);

/// The largest applied norm σ = max_i max(‖f_i‖, ‖t_i‖, ‖r_i × f_i‖) [N or N m]: the radii of
/// Donner2018's balls (19)–(21) are σ/2 at most, and `opt` certifies relative to σ.
double LargestAppliedNorm(const Problem& p);

/// Checks the certificate of a decomposition that claims to solve Donner2018 eq. 17–21: finite
/// iteration count, primal residual, dual residual and duality gap, each ≤ `tol` (they are
/// relative quantities), and h_M within `tol` σ of every ball (19)–(21) (PlausibilityViolation).
::testing::AssertionResult HasPlausibilityCertificate(const Problem& p, const Decomposition& d,
                                                      double tol);

}  // namespace wb::testing
