#pragma once
/// \file
/// Which problems each catalogue method must solve with status `ok`, from the domain its paper
/// and its MethodInfo state, not from what the method happens to return. The conformance and
/// hostility suites fail when a method returns anything else on a required problem, so a
/// method that answered `failed` everywhere could not pass them.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "framework/core/decomposition.hpp"
#include "framework/core/problem.hpp"
#include "framework/method.hpp"
#include "tests/support/canonical_problems.hpp"

namespace wb::testing {

/// True when `method_id` must return ok on the finite problem p:
///  - pm, pinv, nonsqueezing, virtual_linkage, opt, schmidts: every finite problem (each is
///    defined for any n ≥ 1 and any geometry; opt and schmidts solve a feasible problem, h_M = h
///    being feasible for (18)–(21));
///  - gm_plus with its default equal m_i*: Σ r_i = 0 (Erhart2015 eq. 14), to 1e-12 of max ‖r_i‖;
///  - inertia_weighted: positive definite inertias given; erhart_hirche: those and commanded
///    accelerations (Verginis Remark 1, Erhart2016 eq. 53);
///  - beam2d: n = 2, distinct positions, and the problem planar (r_z = f_z = t_x = t_y = 0
///    exactly) [Donner2018 Sec. III-C];
///  - groten_1d: n = 2, no torques, and the forces and the line through both effectors on one
///    axis through the CoM [Donner2018 eq. 8], some force non-zero.
/// Unknown ids are required nothing.
bool MustSolve(const std::string& method_id, const Problem& p);

/// Runs `method` on every problem and checks that each problem MustSolve names is answered
/// with status ok; the failure message lists every required problem that was not.
::testing::AssertionResult SolvesEveryRequiredProblem(Method& method,
                                                      const std::vector<NamedProblem>& problems);

}  // namespace wb::testing
