/// \file
/// The Newton (KKT) system of the interior-point solver: Nesterov–Todd scaling, the block
/// factorisation with the 6 × 6 Schur system of the grasp multipliers, and the reduced solve
/// with iterative refinement.
#include <algorithm>
#include <cmath>

#include "methods/optimization/detail/socp_kernels.hpp"
#include "methods/optimization/detail/socp_solver.hpp"

// The lane helpers take and return packs by value; they are always inlined, so the note that a
// 32-byte vector argument's ABI depends on AVX does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace wb::socp {

WB_LANES_MULTIVERSION bool Solver::ComputeScaling() {
  // Nesterov–Todd scaling of each cone (Vandenberghe, "The CVXOPT linear and quadratic cone
  // program solvers", Sec. 4): W = β (2 v vᵀ − J), W z = W⁻¹ s = λ.
  const Pack zero = Splat(0.0);
  for (Lanes& ln : lanes_) {
    Mask ok = zero == zero;
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.data.any[k]) continue;
      const Pack* s = ln.iter.s.c[k];
      const Pack* z = ln.iter.z.c[k];
      const Pack ss = JDot4(s, s);
      const Pack zz = JDot4(z, z);
      ok &= (ss > zero) & (zz > zero) & (s[0] > zero) & (z[0] > zero);
      ln.factor.s_jnorm2[k] = ss;
      ln.factor.z_jnorm2[k] = zz;
      const Pack sn = lanes::Sqrt(ss);
      const Pack zn = lanes::Sqrt(zz);
      const Pack inv_sn = 1.0 / sn;
      const Pack inv_zn = 1.0 / zn;
      Pack sb[4], zb[4];
#pragma GCC unroll 16
      for (int c = 0; c < 4; ++c) {
        sb[c] = s[c] * inv_sn;
        zb[c] = z[c] * inv_zn;
      }
      const Pack gamma = lanes::Sqrt(0.5 * (1.0 + Dot4(sb, zb)));
      const Pack half_inv_gamma = 0.5 / gamma;
      Pack* wb = ln.factor.wbar.c[k];
      wb[0] = (sb[0] + zb[0]) * half_inv_gamma;
#pragma GCC unroll 16
      for (int c = 1; c < 4; ++c) wb[c] = (sb[c] - zb[c]) * half_inv_gamma;
      ln.factor.beta[k] = lanes::Sqrt(sn / zn);
      ln.factor.inv_beta[k] = 1.0 / ln.factor.beta[k];
      const Pack inv_norm = 1.0 / lanes::Sqrt(2.0 * (wb[0] + 1.0));
      Pack* v = ln.factor.v.c[k];
      v[0] = (wb[0] + 1.0) * inv_norm;
#pragma GCC unroll 16
      for (int c = 1; c < 4; ++c) v[c] = wb[c] * inv_norm;
      ApplyW(ln.factor.beta[k], v, z, ln.factor.lambda.c[k]);
    }
    if (!lanes::All(ok)) return false;
  }
  return true;
}

namespace {
// The head block of the Newton matrix of each block of `ln` (lower triangle into h), with its
// epigraph variables eliminated (their couplings and inverse pivots into ln.factor).
[[gnu::always_inline]] inline void BlockHessian(Lanes& ln, Pack* h) {
  const Pack one = Splat(1.0), zero = Splat(0.0);
  h[0] = one - ln.data.keep[0];
  h[1] = zero;
  h[2] = one - ln.data.keep[1];
  h[3] = zero;
  h[4] = zero;
  h[5] = one - ln.data.keep[2];
  Pack gram_weight[2] = {zero, zero};  // Σ β⁻² of the cones on each map
#pragma GCC unroll 16
  for (int k = 0; k < kSlots; ++k) {
    const int e = kEpigraphOf[k];
    if (!ln.data.any[k]) {
      // An unused epigraph variable stays at zero: no coupling, zero inverse.
      if (e >= 0) {
        for (int r = 0; r < 3; ++r) ln.factor.coupling[e][r] = zero;
        ln.factor.inv_h_uu[e] = zero;
      }
      continue;
    }
    const int j = kMapOf[k];
    const Pack* wb = ln.factor.wbar.c[k];
    Pack m[3];
#pragma GCC unroll 16
    for (int r = 0; r < 3; ++r) {
      m[r] = ln.data.identity[j] ? wb[1 + r]
                                 : ln.data.map[j][0][r] * wb[1] + ln.data.map[j][1][r] * wb[2] +
                                       ln.data.map[j][2][r] * wb[3];
    }
    const Pack ib2 = ln.factor.inv_beta[k] * ln.factor.inv_beta[k] * ln.data.present[k];
    gram_weight[j] += ib2;
    Pack weight = 2.0 * ib2;
    if (e >= 0) {
      const Pack inv_huu = 1.0 / (2.0 * wb[0] * wb[0] - 1.0);
      weight = -2.0 * ib2 * inv_huu;
      const Pack c = -2.0 * wb[0] * inv_huu;
#pragma GCC unroll 16
      for (int r = 0; r < 3; ++r) ln.factor.coupling[e][r] = c * m[r];          // H_zu / H_uu
      ln.factor.inv_h_uu[e] = ln.factor.beta[k] * ln.factor.beta[k] * inv_huu;  // 1 / H_uu
    }
#pragma GCC unroll 16
    for (int c = 0; c < 3; ++c) {
      const Pack wm = weight * m[c];
      for (int r = c; r < 3; ++r) h[Lower(r, c)] += wm * m[r];
    }
  }
  for (int j = 0; j < 2; ++j) {
    if (!ln.data.map_used[j]) continue;
    if (ln.data.identity[j]) {
      h[0] += gram_weight[j];
      h[2] += gram_weight[j];
      h[5] += gram_weight[j];
      continue;
    }
#pragma GCC unroll 16
    for (int q = 0; q < 6; ++q) h[q] += gram_weight[j] * ln.data.gram[j][q];
  }
}

// Sets A H⁻¹ of the pack (ln.factor.a_hinv) and adds A H⁻¹ Aᵀ to the lower triangle `schur`.
[[gnu::always_inline]] inline void AddSchurRows(Lanes& ln, Pack* schur) {
  // With Z = A L⁻ᵀ: A H⁻¹ Aᵀ = Z Zᵀ and A H⁻¹ = Z L⁻¹ (A acts on the heads only, so the
  // 3 × 3 Schur complement is the head block of H⁻¹).
  Pack zr[6][3];
  const Pack* l = ln.factor.l;
  const Pack* id = ln.factor.inv_d;
#pragma GCC unroll 16
  for (int r = 0; r < 6; ++r) {
    const Pack* a = ln.data.a[r];
    Pack* z = zr[r];
    z[0] = a[0] * id[0];
    z[1] = (a[1] - l[1] * z[0]) * id[1];
    z[2] = (a[2] - l[3] * z[0] - l[4] * z[1]) * id[2];
    Pack* w = ln.factor.a_hinv[r];
    w[2] = z[2] * id[2];
    w[1] = (z[1] - l[4] * w[2]) * id[1];
    w[0] = (z[0] - l[1] * w[1] - l[3] * w[2]) * id[0];
  }
#pragma GCC unroll 16
  for (int r = 0; r < 6; ++r) {
#pragma GCC unroll 16
    for (int c = 0; c <= r; ++c) {
      schur[Lower(r, c)] += zr[r][0] * zr[c][0] + zr[r][1] * zr[c][1] + zr[r][2] * zr[c][2];
    }
  }
}

// Sums the lanes of the 21 packed entries into the 6 × 6 Schur matrix and factors it, retried
// once with 1e-14 of its largest diagonal entry added to its diagonal.
[[gnu::always_inline]] inline bool FactorSchur(const Pack* schur, const Vector6d& row_mask,
                                               Matrix6d* schur_matrix,
                                               SmallCholesky<6>* schur_llt) {
  Matrix6d& matrix = *schur_matrix;
  // The lane sums of the 21 entries, four at a time.
  const Pack zero_pack = Splat(0.0);
  double schur_sum[24];
#pragma GCC unroll 6
  for (int q = 0; q < 24; q += 4) {
    const Pack sums =
        lanes::Sum4(schur[q], q + 1 < 21 ? schur[q + 1] : zero_pack,
                    q + 2 < 21 ? schur[q + 2] : zero_pack, q + 3 < 21 ? schur[q + 3] : zero_pack);
    for (int i = 0; i < 4; ++i) schur_sum[q + i] = sums[i];
  }
#pragma GCC unroll 16
  for (int r = 0; r < 6; ++r) {
#pragma GCC unroll 16
    for (int c = 0; c <= r; ++c) {
      matrix(r, c) = schur_sum[Lower(r, c)];
      matrix(c, r) = matrix(r, c);
    }
  }
  matrix.diagonal() += row_mask;
  if (!schur_llt->Compute(matrix)) {
    matrix.diagonal().array() += 1e-14 * matrix.diagonal().maxCoeff();
    if (!schur_llt->Compute(matrix)) return false;
  }
  return true;
}
}  // namespace

WB_LANES_MULTIVERSION bool Solver::Factor() {
  // H = Σ_k G_kᵀ W_k⁻² G_k per block with W_k⁻² = β_k⁻² (2 J w̄_k w̄_kᵀ J − J). For cone k with
  // map M and m = Mᵀ w̄_k,1 this is β⁻² (2 m mᵀ + MᵀM) on the head; an epigraph variable u adds
  // H_zu = −2 β⁻² w̄₀ m and H_uu = β⁻² (2 w̄₀² − 1). Eliminating u leaves
  // β⁻² (MᵀM − 2 m mᵀ / (2 w̄₀² − 1)) on the head (positive definite: ‖m‖² ≤ w̄₀² − 1).
  // Absent variables get a unit diagonal (they appear nowhere, so their step is zero).
  const Pack zero = Splat(0.0);
  Pack schur[21];
  for (Pack& x : schur) x = zero;
  for (Lanes& ln : lanes_) {
    Pack h[6];
    BlockHessian(ln, h);
    if (!FactorLanes3(h, ln.factor.l, ln.factor.inv_d)) return false;
    AddSchurRows(ln, schur);
  }
  return FactorSchur(schur, data_.row_mask, &schur_, &schur_llt_);
}

WB_LANES_MULTIVERSION void Solver::SolveReduced(bool correction, const Vector6d& by, Vector6d* dy) {
  // [0 Aᵀ Gᵀ; A 0 0; G 0 −W²] [dx; dy; dz] = [bx; by; bz]:
  // dz = W⁻²(G dx − bz), H dx + Aᵀ dy = bx + Gᵀ W⁻² bz, (A H⁻¹ Aᵀ) dy = A H⁻¹ r̃ − by.
  // H dx = r is solved by eliminating each epigraph variable u (u = (r_u − H_zuᵀ z) / H_uu).
  // A correction has bz = 0 (see SolveKkt).
  const Pack zero = Splat(0.0);
  Pack rhs[6] = {zero, zero, zero, zero, zero, zero};
  Cones tmp;
  for (Lanes& ln : lanes_) {
    Vars& x = correction ? ln.work.cx : ln.work.dx;
    x = correction ? ln.work.ex : ln.work.bx;
    if (!correction) {
#pragma GCC unroll 16
      for (int k = 0; k < kSlots; ++k) {
        if (ln.data.any[k])
          ApplyWInv2(ln.factor.inv_beta[k], ln.factor.wbar.c[k], ln.work.bz.c[k], tmp.c[k]);
      }
      AddConeTransposes(ln.data, tmp, &x);
    }
#pragma GCC unroll 16
    for (int q = 0; q < kVars; ++q) x.v[q] *= ln.data.keep[q];
#pragma GCC unroll 16
    for (int c = 0; c < 3; ++c)
      x.v[c] -= x.v[3] * ln.factor.coupling[0][c] + x.v[4] * ln.factor.coupling[1][c];
    Solve3(ln.factor.l, ln.factor.inv_d, x.v);
#pragma GCC unroll 16
    for (int r = 0; r < 6; ++r) {
      rhs[r] += RowTimes(ln.data.a, r, x.v);
    }
  }
  const Pack sums[2] = {lanes::Sum4(rhs[0], rhs[1], rhs[2], rhs[3]),
                        lanes::Sum4(rhs[4], rhs[5], zero, zero)};
  Vector6d total;
#pragma GCC unroll 16
  for (int r = 0; r < 6; ++r) total(r) = (sums[r / 4][r % 4] - by(r)) * (1.0 - data_.row_mask(r));
  *dy = schur_llt_.Solve(total);
  Pack dyp[6];
#pragma GCC unroll 16
  for (int r = 0; r < 6; ++r) dyp[r] = Splat((*dy)(r));
  for (Lanes& ln : lanes_) {
    Vars& x = correction ? ln.work.cx : ln.work.dx;
    Cones& dz = correction ? ln.work.cz : ln.work.dz;
    Cones& gx = correction ? ln.work.gcx : ln.work.gdx;
#pragma GCC unroll 16
    for (int c = 0; c < 3; ++c) {
      x.v[c] -= ColumnTimes(ln.factor.a_hinv, c, dyp);
    }
#pragma GCC unroll 16
    for (int e = 0; e < 2; ++e) {
      x.v[3 + e] = x.v[3 + e] * ln.factor.inv_h_uu[e] -
                   (ln.factor.coupling[e][0] * x.v[0] + ln.factor.coupling[e][1] * x.v[1] +
                    ln.factor.coupling[e][2] * x.v[2]);
    }
    ConeProducts(ln.data, x, &gx);
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.data.any[k]) continue;
      Pack d[4];
#pragma GCC unroll 16
      for (int c = 0; c < 4; ++c) d[c] = correction ? gx.c[k][c] : gx.c[k][c] - ln.work.bz.c[k][c];
      ApplyWInv2(ln.factor.inv_beta[k], ln.factor.wbar.c[k], d, dz.c[k]);
    }
  }
}

namespace {
// Residual of the dual and equality rows of the unreduced system for the direction (dx, dy,
// dz) in the packs: the dual rows' into ln.work.ex, the equality rows' into `ey`; returns the
// squared norm of both. The z rows hold by construction (dz = W⁻²(G dx − bz)); their computed
// residual bz − G dx + W² dz would be the rounding of W² W⁻², which near the optimum (W²
// ill-conditioned) exceeds the error it measures, and correcting for it only adds that noise.
// Their errors move the iterate along the central path, not off the feasible set: ds is taken
// from the primal equation.
[[gnu::always_inline]] inline double RefinementResidual(std::vector<Lanes>& lanes,
                                                        const Vector6d& row_mask,
                                                        const Vector6d& by, const Vector6d& dy,
                                                        Vector6d* ey_out) {
  const Pack zero = Splat(0.0);
  Cones neg_dz;
  Pack dyp[6], ey[6];
#pragma GCC unroll 16
  for (int r = 0; r < 6; ++r) {
    dyp[r] = Splat(dy(r));
    ey[r] = zero;
  }
  Pack e2p = zero;
  for (Lanes& ln : lanes) {
    ln.work.ex = ln.work.bx;
#pragma GCC unroll 16
    for (int c = 0; c < 3; ++c) {
      ln.work.ex.v[c] -= ColumnTimes(ln.data.a, c, dyp);
    }
#pragma GCC unroll 16
    for (int r = 0; r < 6; ++r) {
      ey[r] += RowTimes(ln.data.a, r, ln.work.dx.v);
    }
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.data.any[k]) continue;
#pragma GCC unroll 16
      for (int c = 0; c < 4; ++c) neg_dz.c[k][c] = -ln.work.dz.c[k][c];
    }
    AddConeTransposes(ln.data, neg_dz, &ln.work.ex);
#pragma GCC unroll 16
    for (int q = 0; q < kVars; ++q) {
      const Pack e = ln.work.ex.v[q] * ln.data.keep[q];
      e2p += e * e;
    }
  }
  const Pack sums[2] = {lanes::Sum4(ey[0], ey[1], ey[2], ey[3]),
                        lanes::Sum4(ey[4], ey[5], e2p, zero)};
  Vector6d& eyv = *ey_out;
#pragma GCC unroll 16
  for (int r = 0; r < 6; ++r) eyv(r) = by(r) - sums[r / 4][r % 4];
  return eyv.cwiseProduct(Vector6d::Ones() - row_mask).squaredNorm() + sums[1][2];
}
}  // namespace

WB_LANES_MULTIVERSION void Solver::SolveKkt(const Vector6d& by, Vector6d* dy,
                                            int refinement_steps) {
  SolveReduced(false, by, dy);
  if (refinement_steps <= 0) return;
  const Pack zero = Splat(0.0);
  Pack acc = zero;
  Pack t[4];
  for (const Lanes& ln : lanes_) {
    for (const Pack& b : ln.work.bx.v) acc += b * b;
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.data.any[k]) continue;
      ApplyWInv(ln.factor.inv_beta[k], ln.factor.v.c[k], ln.work.bz.c[k], t);
      acc += Dot4(t, t);
    }
  }
  const double rhs2 = std::max(by.squaredNorm() + lanes::Sum(acc), 1e-300);
  double prev_e2 = 0.0;
  for (int step = 0; step < refinement_steps; ++step) {
    Vector6d eyv;
    const double e2 = RefinementResidual(lanes_, data_.row_mask, by, *dy, &eyv);
    // Stop when converged to round-off (relative residual 1e-13) or no longer contracting.
    if (e2 <= 1e-26 * rhs2 || (step > 0 && e2 > 0.25 * prev_e2)) break;
    prev_e2 = e2;
    Vector6d cy;
    SolveReduced(true, eyv, &cy);
    *dy += cy;
    for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
      for (int q = 0; q < kVars; ++q) ln.work.dx.v[q] += ln.work.cx.v[q];
#pragma GCC unroll 16
      for (int k = 0; k < kSlots; ++k) {
        if (!ln.data.any[k]) continue;
#pragma GCC unroll 16
        for (int c = 0; c < 4; ++c) {
          ln.work.dz.c[k][c] += ln.work.cz.c[k][c];
          ln.work.gdx.c[k][c] += ln.work.gcx.c[k][c];
        }
      }
    }
  }
}

}  // namespace wb::socp
