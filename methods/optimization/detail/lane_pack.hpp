#pragma once
/// \file
/// Four-lane double-precision packs for the interior-point solver's structure-of-arrays
/// iteration. Every block (an effector's force or torque block) runs the same arithmetic, so
/// the solver stores each quantity of four blocks side by side and one packed instruction
/// serves all of them: lane l of pack p belongs to block 4p + l. The baseline build splits each
/// operation into SSE2 halves, so no code path or ABI depends on the CPU; other targets use the
/// compiler's generic vector lowering.

#include <cmath>

/// Compiles the function it marks three times, for the x86-64 baseline, for x86-64-v3 (AVX2,
/// FMA: three-operand and fused multiply-add forms of the same packed arithmetic) and for
/// x86-64-v4 (the same instructions in AVX-512's encoding, with 32 vector registers instead of
/// 16, so fewer spills), and selects one when the program loads, from the CPU's features (GCC
/// function multiversioning). The v3 and v4 versions compute bit-identical results; the
/// baseline version differs from them only in rounding (a fused multiply-add rounds once).
/// Defining WB_LANES_BASELINE_ONLY (CMake option WB_LANES_MULTIVERSION=OFF, as in the
/// sanitizer preset) builds the baseline version alone, so that the test suite runs it too.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__) && \
    !defined(WB_LANES_BASELINE_ONLY)
#define WB_LANES_MULTIVERSION \
  __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define WB_LANES_MULTIVERSION
#endif

// The packs are passed by value only between always-inlined helpers, so the note that a
// 32-byte vector argument's ABI depends on AVX does not apply.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"

namespace wb::lanes {

/// Number of effectors per pack.
constexpr int kWidth = 4;

/// Four doubles, one per lane (GCC/Clang vector extension: arithmetic is lane-wise). The
/// x86-64-v3 build computes on one AVX register; the baseline build splits each operation
/// into two SSE2 halves. The alignment is explicit because without AVX the compiler would
/// give the type 16-byte alignment, while the AVX build's aligned loads need 32.
typedef double Pack __attribute__((vector_size(32), aligned(32)));
/// Lane-wise comparison result: all bits set where true.
typedef long long Mask __attribute__((vector_size(32), aligned(32)));

/// Every lane equal to x.
[[gnu::always_inline]] inline Pack Splat(double x) { return Pack{x, x, x, x}; }

/// Lane-wise IEEE square root (one packed instruction: sqrt without errno).
[[gnu::always_inline]] inline Pack Sqrt(Pack x) {
  return Pack{__builtin_sqrt(x[0]), __builtin_sqrt(x[1]), __builtin_sqrt(x[2]),
              __builtin_sqrt(x[3])};
}

/// Lane-wise minimum (b where the operands are unordered).
[[gnu::always_inline]] inline Pack Min(Pack a, Pack b) { return a < b ? a : b; }

/// Lane-wise maximum (b where the operands are unordered).
[[gnu::always_inline]] inline Pack Max(Pack a, Pack b) { return a > b ? a : b; }

/// a where m is set, else b.
[[gnu::always_inline]] inline Pack Select(Mask m, Pack a, Pack b) { return m ? a : b; }

/// True when m is set in every lane.
[[gnu::always_inline]] inline bool All(Mask m) {
  return m[0] != 0 && m[1] != 0 && m[2] != 0 && m[3] != 0;
}

/// Sum of the lanes.
[[gnu::always_inline]] inline double Sum(Pack x) { return (x[0] + x[1]) + (x[2] + x[3]); }

/// The lane sums of four packs as one pack: lane i holds Sum of the i-th argument, summed in
/// the same order as Sum, so the results are bit-identical (two shuffle-add rounds instead
/// of four separate horizontal sums).
[[gnu::always_inline]] inline Pack Sum4(Pack a, Pack b, Pack c, Pack d) {
  // ab = (a0 + a1, b0 + b1, a2 + a3, b2 + b3), cd likewise.
  const Pack ab =
      __builtin_shufflevector(a, b, 0, 4, 2, 6) + __builtin_shufflevector(a, b, 1, 5, 3, 7);
  const Pack cd =
      __builtin_shufflevector(c, d, 0, 4, 2, 6) + __builtin_shufflevector(c, d, 1, 5, 3, 7);
  return __builtin_shufflevector(ab, cd, 0, 1, 4, 5) + __builtin_shufflevector(ab, cd, 2, 3, 6, 7);
}

/// Smallest lane.
[[gnu::always_inline]] inline double Smallest(Pack x) {
  const double a = x[0] < x[1] ? x[0] : x[1], b = x[2] < x[3] ? x[2] : x[3];
  return a < b ? a : b;
}

/// Largest lane.
[[gnu::always_inline]] inline double Largest(Pack x) {
  const double a = x[0] > x[1] ? x[0] : x[1], b = x[2] > x[3] ? x[2] : x[3];
  return a > b ? a : b;
}

}  // namespace wb::lanes

#pragma GCC diagnostic pop
