#pragma once
/// \file
/// Fake scenes and methods for the runner, experiment and results tests: the runner takes the
/// catalogues as arguments, so these tests do not depend on Bullet scenes or real methods.
///
/// Scene "fake" (scenarios "agree", "squeeze"): two effectors at x = ∓0.5 m share a common
/// push f_c(t) equally; in "squeeze" they also press towards each other with `squeeze_N`, so
/// the true F_I is squeeze_N (opposing forces along the line joining them) and T_I is 0.
/// Method "split" (equal split of the resultant) recovers that truth exactly.

#include <atomic>

#include "framework/catalog.hpp"
#include "framework/scene.hpp"

namespace wb::testing {

/// Number of SetWarmStart(true) calls on the "iterative" fake since the last reset.
extern std::atomic<int> g_warm_start_enabled;

/// Milliseconds the "slow_setup" fake sleeps in Prepare.
constexpr int kSlowSetupMs = 300;

/// "split", "iterative", "flaky" (every k-th sample fails), "thrower" (throws after k samples),
/// "slow_setup" (sleeps kSlowSetupMs in Prepare, then splits), "unavailable" (not built).
const MethodCatalog& FakeMethods();

/// "fake" (see the file comment) and "snapshot" (no scenarios, not a time series).
const SceneCatalog& FakeScenes();

}  // namespace wb::testing
