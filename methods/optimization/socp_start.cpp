/// \file
/// Start points of the interior-point solver: the least-squares cold start of CVXOPT
/// `coneqp` and the warm start from the previous solution.
#include <algorithm>
#include <cmath>

#include "methods/optimization/detail/socp_kernels.hpp"
#include "methods/optimization/detail/socp_solver.hpp"

// The lane helpers take and return packs by value; they are always inlined, so the note that a
// 32-byte vector argument's ABI depends on AVX does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace wb::socp {

void Solver::SetIdentityScaling() {
  const Pack one = Splat(1.0), zero = Splat(0.0);
  for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      ln.factor.beta[k] = one;
      ln.factor.inv_beta[k] = one;
#pragma GCC unroll 16
      for (int c = 0; c < 4; ++c) {
        ln.factor.wbar.c[k][c] = c == 0 ? one : zero;
        ln.factor.v.c[k][c] = ln.factor.wbar.c[k][c];
        ln.factor.lambda.c[k][c] = ln.iter.z.c[k][c];
      }
    }
  }
}

WB_LANES_MULTIVERSION void Solver::ColdStartPoint() {
  // Least-squares start of CVXOPT `coneqp` with W = I: the primal point minimises ‖s‖ subject
  // to G x + s = h, A x = b; the dual point minimises ‖z‖ subject to Gᵀz + Aᵀy + c = 0; both
  // are shifted into the cone interior along e. Absent cones sit at e.
  const Pack zero = Splat(0.0), one = Splat(1.0);
  SetIdentityScaling();
  Factor();  // H = GᵀG + masks is positive definite by construction.
  for (Lanes& ln : lanes_) {
    for (Pack& x : ln.work.bx.v) x = zero;
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.data.any[k]) continue;
#pragma GCC unroll 16
      for (int c = 0; c < 4; ++c) ln.work.bz.c[k][c] = ln.data.h_cone[k][c] * ln.data.present[k];
    }
  }
  Vector6d dy;
  SolveKkt(data_.b, &dy, 1);
  Pack shift_s = Splat(-1.0);
  for (Lanes& ln : lanes_) {
    ln.memory.x0 = ln.work.dx;
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.data.any[k]) continue;
      // dz = 0 for an absent cone.
      Pack* s0 = ln.memory.s0.c[k];
      s0[0] = (one - ln.data.present[k]) - ln.work.dz.c[k][0];
#pragma GCC unroll 16
      for (int c = 1; c < 4; ++c) s0[c] = -ln.work.dz.c[k][c];
      shift_s = lanes::Max(shift_s, ConeShift(s0));
    }
  }
  for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
    for (int q = 0; q < kVars; ++q) ln.work.bx.v[q] = q < 3 ? zero : -ln.data.cost_u[q - 3];
    for (auto& bz : ln.work.bz.c)
      for (Pack& x : bz) x = zero;
  }
  SolveKkt(Vector6d::Zero(), &memory_.y0, 1);
  Pack shift_z = Splat(-1.0);
  for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.data.any[k]) continue;
      Pack* z0 = ln.memory.z0.c[k];
      z0[0] = (one - ln.data.present[k]) + ln.work.dz.c[k][0];
#pragma GCC unroll 16
      for (int c = 1; c < 4; ++c) z0[c] = ln.work.dz.c[k][c];
      shift_z = lanes::Max(shift_z, ConeShift(z0));
    }
  }
  const double ss = lanes::Largest(shift_s), sz = lanes::Largest(shift_z);
  for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.data.any[k]) continue;
      if (ss >= 0.0) ln.memory.s0.c[k][0] += (1.0 + ss) * ln.data.present[k];
      if (sz >= 0.0) ln.memory.z0.c[k][0] += (1.0 + sz) * ln.data.present[k];
    }
  }
}

void Solver::StartFromColdPoint() {
  y_ = memory_.y0;
  for (Lanes& ln : lanes_) {
    ln.iter.x = ln.memory.x0;
    ln.iter.s = ln.memory.s0;
    ln.iter.z = ln.memory.z0;
  }
}

[[gnu::always_inline]] inline void Solver::WarmSlacks(double theta, const Pack* eq) {
  const Pack zero = Splat(0.0), one = Splat(1.0);
  Cones gx{};  // zeroed: ConeProducts writes only the present slots
  Pack largest = zero, centring = zero;
  for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
    for (int c = 0; c < 3; ++c) ln.iter.x.v[c] += ColumnTimes(ln.data.a, c, eq);
    ConeProducts(ln.data, ln.iter.x, &gx);
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.data.any[k]) continue;
      Pack* s = ln.iter.s.c[k];
      Pack* z = ln.iter.z.c[k];
#pragma GCC unroll 16
      for (int c = 0; c < 4; ++c) {
        s[c] = ln.data.h_cone[k][c] - gx.c[k][c];
        z[c] = ln.memory.prev_z.c[k][c];
        if (theta > 0.0) z[c] = (1.0 - theta) * z[c] + theta * ln.memory.z0.c[k][c];
      }
      // A slack pushed ε out of its cone by the data change is centred with its multiplier
      // z₀ at sᵀz ≈ ε z₀: the margin a restart needs (see SocpIpmSettings).
      largest = lanes::Max(largest, ln.data.present[k] * z[0]);
      centring = lanes::Max(
          centring, ln.data.present[k] * lanes::Max(zero, ConeShift(s)) * lanes::Max(one, z[0]));
    }
  }
  warm_.largest_multiplier = lanes::Largest(largest);
  warm_.centring_margin = lanes::Largest(centring);
}

[[gnu::always_inline]] inline void Solver::MoveIntoCones(double tau) {
  const Pack zero = Splat(0.0), one = Splat(1.0);
  const Pack tau_p = Splat(tau);
  for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.data.any[k]) continue;
      Pack* s = ln.iter.s.c[k];
      Pack* z = ln.iter.z.c[k];
      // Balanced margins: s moves τ / max(1, z₀) and z moves τ / max(1, s₀) into the cone,
      // so every pair restarts at sᵀz ≈ 2τ however large its multiplier.
      const Pack tau_s = tau_p / lanes::Max(one, z[0]);
      const Pack tau_z = tau_p / lanes::Max(one, s[0]);
      s[0] += ln.data.present[k] * lanes::Max(zero, tau_s + ConeShift(s));
      z[0] += ln.data.present[k] * lanes::Max(zero, tau_z + ConeShift(z));
    }
  }
}

WB_LANES_MULTIVERSION void Solver::StartFromPrevious(const SocpIpmSettings& settings,
                                                     double margin) {
  // Previous solution (rescaled to this σ) blended with this problem's cold start point;
  // the slacks are recomputed from the new data (s = h − G x, so the cone rows of the
  // primal residual vanish) and s and z are moved a margin τ into their cones along e. The
  // previous optimum is strictly complementary but sits on the cone boundaries (s ∘ z ≈ 0
  // with one factor ≈ 0); the margin re-centres each pair at μ ≈ τ ‖·‖, far below the cold
  // start's μ ≈ 1, so the run starts well centred close to the new optimum. The margins are
  // balanced per cone (below): a ball whose multiplier is large (z₀ ≫ 1, nearly parallel
  // applied forces) would otherwise restart at sᵀz ≈ τ z₀, far off the centre of the others.
  const double theta = settings.warm_blend;
  // The previous optimum sits on cone boundaries; the farther the data moved, the farther
  // the new optimum lies from it, and the deeper the start must be to stay centred.
  double change = 0.0;
  for (size_t i = 0; i < data_.effectors.size(); ++i) {
    change = std::max(change, (data_.effectors[i].h_in - memory_.prev_h[i]).norm());
  }
  const double tau =
      margin > 0.0
          ? margin
          : std::max(settings.warm_margin, settings.warm_margin_per_change * change / data_.scale);
  const double rescale = memory_.prev_scale / data_.scale;
  y_ = data_.untransform * memory_.prev_y;
  if (theta > 0.0) y_ = (1.0 - theta) * y_ + theta * memory_.y0;
  // The previous x violates this problem's equalities A x = b only by the change of b (and
  // of A); since the kept rows of A are orthonormal, x + Aᵀ(b − A x) satisfies them.
  const Pack zero = Splat(0.0);
  Pack ax[6] = {zero, zero, zero, zero, zero, zero};
  for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
    for (int q = 0; q < kVars; ++q) {
      ln.iter.x.v[q] = rescale * ln.memory.prev_x.v[q];
      if (theta > 0.0) ln.iter.x.v[q] = (1.0 - theta) * ln.iter.x.v[q] + theta * ln.memory.x0.v[q];
    }
#pragma GCC unroll 16
    for (int rw = 0; rw < 6; ++rw) ax[rw] += RowTimes(ln.data.a, rw, ln.iter.x.v);
  }
  Pack eq[6];
#pragma GCC unroll 16
  for (int rw = 0; rw < 6; ++rw)
    eq[rw] = Splat((data_.b(rw) - lanes::Sum(ax[rw])) * (1.0 - data_.row_mask(rw)));
  WarmSlacks(theta, eq);
  warm_.margin = tau;
  MoveIntoCones(tau);
}

}  // namespace wb::socp
