#pragma once
/// \file
/// Two-lane double-precision packs for the interior-point solver's structure-of-arrays
/// iteration. Every effector runs the same arithmetic, so the solver stores each quantity of
/// two effectors side by side and one packed instruction serves both: lane l of pack p belongs
/// to effector 2p + l. SSE2 is the x86-64 baseline, so no code path or ABI depends on the CPU;
/// other targets use the compiler's generic vector lowering.

#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

/// Compiles the function it marks twice, for the x86-64 baseline and for x86-64-v3 (AVX2,
/// FMA: three-operand and fused multiply-add forms of the same packed arithmetic), and selects
/// one when the program loads, from the CPU's features (GCC function multiversioning). The
/// two versions differ only in rounding (a fused multiply-add rounds once).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define WB_LANES_MULTIVERSION __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define WB_LANES_MULTIVERSION
#endif

namespace wb::lanes {

/// Number of effectors per pack.
constexpr int kWidth = 2;

/// Two doubles, one per lane (GCC/Clang vector extension: arithmetic is lane-wise).
typedef double Pack __attribute__((vector_size(16)));
/// Lane-wise comparison result: all bits set where true.
typedef long long Mask __attribute__((vector_size(16)));

/// Both lanes equal to x.
[[gnu::always_inline]] inline Pack Splat(double x) { return Pack{x, x}; }

/// Lane-wise IEEE square root.
[[gnu::always_inline]] inline Pack Sqrt(Pack x) {
#if defined(__SSE2__)
  return _mm_sqrt_pd(x);
#else
  return Pack{std::sqrt(x[0]), std::sqrt(x[1])};
#endif
}

/// Lane-wise minimum (for ordered operands).
[[gnu::always_inline]] inline Pack Min(Pack a, Pack b) {
#if defined(__SSE2__)
  return _mm_min_pd(a, b);
#else
  return Pack{a[0] < b[0] ? a[0] : b[0], a[1] < b[1] ? a[1] : b[1]};
#endif
}

/// Lane-wise maximum (for ordered operands).
[[gnu::always_inline]] inline Pack Max(Pack a, Pack b) {
#if defined(__SSE2__)
  return _mm_max_pd(a, b);
#else
  return Pack{a[0] > b[0] ? a[0] : b[0], a[1] > b[1] ? a[1] : b[1]};
#endif
}

/// a where m is set, else b.
[[gnu::always_inline]] inline Pack Select(Mask m, Pack a, Pack b) { return m ? a : b; }

/// True when m is set in every lane.
[[gnu::always_inline]] inline bool All(Mask m) { return m[0] != 0 && m[1] != 0; }

/// Sum of the lanes.
[[gnu::always_inline]] inline double Sum(Pack x) { return x[0] + x[1]; }

/// Smallest lane.
[[gnu::always_inline]] inline double Smallest(Pack x) { return x[0] < x[1] ? x[0] : x[1]; }

/// Largest lane.
[[gnu::always_inline]] inline double Largest(Pack x) { return x[0] > x[1] ? x[0] : x[1]; }

}  // namespace wb::lanes
