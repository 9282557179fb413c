#pragma once
/// \file
/// The packed cone kernels of the interior-point solver (socp_ipm.hpp): Nesterov–Todd scaling
/// products, the step to a cone's boundary, the 3 × 3 Cholesky factor and solve of a block, and
/// the products with the cone maps G_k. Every kernel is always inlined into the multiversioned
/// function that calls it (detail/lane_pack.hpp), so it is compiled for that function's target.
/// Internal to the solver; not installed.

#include <limits>

#include "methods/optimization/detail/socp_workspace.hpp"

// The lane helpers take and return packs by value; they are always inlined, so the note that a
// 32-byte vector argument's ABI depends on AVX does not apply.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"

namespace wb::socp {

using lanes::Mask;
using lanes::Splat;

// Cone slot k of a block (kSlots): its 3 × 3 map (0: B_f or B_t, 1: S(r̂) B_f), its
// sign σ_k (−1 for the epigraph cones K1, K2, K3; +1 for the balls) and its epigraph variable
// as an index among the block's two (−1: none; the variable is 3 + that index).
constexpr int kMapOf[kSlots] = {0, 1, 0, 1};
constexpr double kSignOf[kSlots] = {-1.0, -1.0, 1.0, 1.0};
constexpr int kEpigraphOf[kSlots] = {0, 1, -1, -1};
// The effector's cone (0–5: K1, K2, B1, B2, K3, B3) in slot k of its force block and of its
// torque block (−1: the slot is absent).
constexpr int kForceCone[kSlots] = {0, 1, 2, 3};
constexpr int kTorqueCone[kSlots] = {4, -1, 5, -1};
// Index of entry (i, j), i ≥ j, of a lower triangle stored row by row (00, 10, 11, 20, ...).
constexpr int Lower(int i, int j) { return i * (i + 1) / 2 + j; }

[[gnu::always_inline]] inline Pack Dot4(const Pack* a, const Pack* b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
}
// xᵀ J y.
[[gnu::always_inline]] inline Pack JDot4(const Pack* a, const Pack* b) {
  return a[0] * b[0] - (a[1] * b[1] + a[2] * b[2] + a[3] * b[3]);
}
// Distance of x outside the cone along e: inf{α : x + α e ∈ Q} (negative inside).
[[gnu::always_inline]] inline Pack ConeShift(const Pack* x) {
  return lanes::Sqrt(x[1] * x[1] + x[2] * x[2] + x[3] * x[3]) - x[0];
}

// W x, W⁻¹ x and W⁻² x for W = β (2 v vᵀ − J), W² = β² (2 w̄ w̄ᵀ − J); the inverses take
// 1/β (stored with the scaling, so that no solve divides). `out` may alias `x`.
[[gnu::always_inline]] inline void ApplyW(Pack beta, const Pack* v, const Pack* x, Pack* out) {
  const Pack t = 2.0 * Dot4(v, x);
  out[0] = beta * (t * v[0] - x[0]);
  for (int c = 1; c < 4; ++c) out[c] = beta * (t * v[c] + x[c]);
}
[[gnu::always_inline]] inline void ApplyWInv(Pack inv_beta, const Pack* v, const Pack* x,
                                             Pack* out) {
  // W⁻¹ = β⁻¹ (2 J v vᵀ J − J) = β⁻¹ J (2 v vᵀ J − I).
  const Pack t = 2.0 * JDot4(v, x);
  out[0] = inv_beta * (t * v[0] - x[0]);
  for (int c = 1; c < 4; ++c) out[c] = inv_beta * (x[c] - t * v[c]);
}
[[gnu::always_inline]] inline void ApplyWInv2(Pack inv_beta, const Pack* wb, const Pack* x,
                                              Pack* out) {
  const Pack ib2 = inv_beta * inv_beta;
  const Pack t = 2.0 * JDot4(wb, x);
  out[0] = ib2 * (t * wb[0] - x[0]);
  for (int c = 1; c < 4; ++c) out[c] = ib2 * (x[c] - t * wb[c]);
}

// SocMaxStep lane by lane, for x in the interior with c = xᵀ J x known: the smallest of `cap`
// and the step at which x + α d leaves the cone.
[[gnu::always_inline]] inline Pack SocMaxStepLanes(const Pack* x, Pack c, const Pack* d, Pack cap) {
  const Pack zero = Splat(0.0);
  const Pack a = JDot4(d, d);
  const Pack b = JDot4(x, d);
  const Pack disc = b * b - a * c;
  const Pack root = lanes::Sqrt(lanes::Max(disc, zero));
  // One division: each lane takes one of the two quotients.
  const Mask negative = b < zero;
  const Pack alpha = lanes::Select(negative, c, b + root) / lanes::Select(negative, root - b, -a);
  // q grows for α > 0, or a > 0, b < 0 and no real root: no limit.
  const Mask unlimited = ((a >= zero) & (b >= zero)) | ~(disc >= zero);
  return lanes::Select(unlimited, cap, lanes::Min(cap, alpha));
}

// Lane-wise Cholesky factor of the 3 × 3 lower triangle h (00, 10, 11, 20, 21, 22) into l (same
// layout) and the inverse diagonal; returns the lanes whose pivots were positive and finite.
[[gnu::always_inline]] inline Mask Cholesky3(const Pack* h, Pack* l, Pack* inv_d) {
  const Pack zero = Splat(0.0);
  const Pack inf = Splat(std::numeric_limits<double>::infinity());
  const Pack d0 = h[0];
  l[0] = lanes::Sqrt(d0);
  inv_d[0] = 1.0 / l[0];
  l[1] = h[1] * inv_d[0];
  l[3] = h[3] * inv_d[0];
  const Pack d1 = h[2] - l[1] * l[1];
  l[2] = lanes::Sqrt(d1);
  inv_d[1] = 1.0 / l[2];
  l[4] = (h[4] - l[3] * l[1]) * inv_d[1];
  const Pack d2 = h[5] - l[3] * l[3] - l[4] * l[4];
  l[5] = lanes::Sqrt(d2);
  inv_d[2] = 1.0 / l[5];
  return (d0 > zero) & (d0 < inf) & (d1 > zero) & (d1 < inf) & (d2 > zero) & (d2 < inf);
}

// Factors h lane-wise; a lane that fails is retried with 1e-14 of its largest diagonal entry
// added to its diagonal. Returns false when a lane still fails.
[[gnu::always_inline]] inline bool FactorLanes3(Pack* h, Pack* l, Pack* inv_d) {
  const Mask ok = Cholesky3(h, l, inv_d);
  if (lanes::All(ok)) return true;
  const Pack shift =
      lanes::Select(ok, Splat(0.0), 1e-14 * lanes::Max(lanes::Max(h[0], h[2]), h[5]));
  h[0] += shift;
  h[2] += shift;
  h[5] += shift;
  return lanes::All(Cholesky3(h, l, inv_d));
}

// Solves L Lᵀ x = r in place (l, inv_d from Cholesky3).
[[gnu::always_inline]] inline void Solve3(const Pack* l, const Pack* inv_d, Pack* r) {
  const Pack y0 = r[0] * inv_d[0];
  const Pack y1 = (r[1] - l[1] * y0) * inv_d[1];
  const Pack y2 = (r[2] - l[3] * y0 - l[4] * y1) * inv_d[2];
  r[2] = y2 * inv_d[2];
  r[1] = (y1 - l[4] * r[2]) * inv_d[1];
  r[0] = (y0 - l[1] * r[1] - l[3] * r[2]) * inv_d[0];
}

// Row r of a 6 × 3 pack matrix times the head x: (M x)_r, summed in column order.
[[gnu::always_inline]] inline Pack RowTimes(const Pack (&m)[6][3], int r, const Pack* x) {
  return m[r][0] * x[0] + m[r][1] * x[1] + m[r][2] * x[2];
}

// Column c of a 6 × 3 pack matrix times y: (Mᵀ y)_c, summed in row order.
[[gnu::always_inline]] inline Pack ColumnTimes(const Pack (&m)[6][3], int c, const Pack* y) {
  Pack acc = m[0][c] * y[0];
#pragma GCC unroll 6
  for (int r = 1; r < 6; ++r) acc += m[r][c] * y[r];
  return acc;
}

// G_k x for every cone k present in some lane of the pack (0 in the lanes where it is absent);
// a cone absent from every lane is not written.
[[gnu::always_inline]] inline void ConeProducts(const LaneData& data, const Vars& x, Cones* out) {
  Pack p[2][3] = {};
#pragma GCC unroll 2
  for (int j = 0; j < 2; ++j) {
    if (!data.map_used[j]) continue;
#pragma GCC unroll 3
    for (int r = 0; r < 3; ++r) {
      p[j][r] = data.identity[j] ? x.v[r]
                                 : data.map[j][r][0] * x.v[0] + data.map[j][r][1] * x.v[1] +
                                       data.map[j][r][2] * x.v[2];
    }
  }
#pragma GCC unroll 4
  for (int k = 0; k < kSlots; ++k) {
    if (!data.any[k]) continue;
    const int e = kEpigraphOf[k];
    out->c[k][0] = e < 0 ? Splat(0.0) : data.sign[k] * x.v[3 + e];
#pragma GCC unroll 3
    for (int r = 0; r < 3; ++r) out->c[k][1 + r] = data.sign[k] * p[kMapOf[k]][r];
  }
}

// Adds Σ_k G_kᵀ y_k over the present cones of the pack to x.
[[gnu::always_inline]] inline void AddConeTransposes(const LaneData& data, const Cones& y,
                                                     Vars* x) {
  Pack acc[2][3] = {};
#pragma GCC unroll 4
  for (int k = 0; k < kSlots; ++k) {
    if (!data.any[k]) continue;
    const int j = kMapOf[k];
#pragma GCC unroll 3
    for (int r = 0; r < 3; ++r) acc[j][r] += data.sign[k] * y.c[k][1 + r];
    const int e = kEpigraphOf[k];
    if (e >= 0) x->v[3 + e] += data.sign[k] * y.c[k][0];
  }
#pragma GCC unroll 2
  for (int j = 0; j < 2; ++j) {
    if (!data.map_used[j]) continue;
#pragma GCC unroll 3
    for (int c = 0; c < 3; ++c) {
      x->v[c] += data.identity[j] ? acc[j][c]
                                  : data.map[j][0][c] * acc[j][0] + data.map[j][1][c] * acc[j][1] +
                                        data.map[j][2][c] * acc[j][2];
    }
  }
}

}  // namespace wb::socp

#pragma GCC diagnostic pop
