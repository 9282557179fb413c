#pragma once
/// \file
/// The storage of the interior-point solver (socp_ipm.hpp), by role: the problem data set up
/// once per solve, the iterate, the scaling and factors of one Newton system, the work space of
/// the residuals and directions, and the memory of start points, the previous solution (warm
/// start) and the best iterate. Internal to the solver; not installed.
///
/// Layout: every effector contributes a force block and a torque block of the same form (a
/// 3-vector head, two epigraph variables, four cone slots) and every block runs the same
/// arithmetic, so the iteration works on packs of lanes::kWidth blocks stored as structures of
/// arrays (`Lanes`), one packed instruction per operation for all of them: the force blocks of
/// all effectors, then their torque blocks (n = 2 fills one pack). Only the 6 × 6 Schur system
/// and the scalar reductions (gap, residual norms, step length) leave the packs.

#include <vector>

#include "framework/core/types.hpp"
#include "methods/optimization/detail/lane_pack.hpp"
#include "methods/optimization/detail/small_cholesky.hpp"

namespace wb::socp {

using lanes::Pack;
using Vector4 = Eigen::Vector4d;
using Vector5 = Eigen::Matrix<double, 5, 1>;
using Matrix63 = Eigen::Matrix<double, 6, 3>;

/// Cones per effector: K1, K2, B1, B2 act on the force block, K3, B3 on the torque block.
constexpr int kCones = 6;
/// Cone slots of a block (an effector's force or its torque block): 0 the epigraph cone of the
/// first epigraph variable on map 0, 1 that of the second on map 1, 2 the ball on map 0 and 3
/// the ball on map 1. Map 0 is B_f or B_t, map 1 is S(r̂) B_f.
constexpr int kSlots = 4;
/// Variables of a block: the 3-vector head (0–2) and two epigraph variables (3, 4).
constexpr int kVars = 5;

/// One effector's problem data (scalar; packed into `Lanes` for the iteration). Every cone k
/// reads its 4-vector as
///   G_k v = σ_k (v_e(k) or 0, M_map(k) v_head)    (σ_k = −1 for K1, K2, K3; +1 for the balls)
/// with one of three 3 × 3 maps: B_f (K1, B1), S(r̂) B_f (K2, B2) and B_t (K3, B3); e(k) is
/// the epigraph variable of K1, K2, K3. The Newton system is formed from these maps directly.
struct Effector {
  Matrix3d map[3];                   ///< B_f, S(r̂) B_f, B_t
  Vector3d off_f;                    ///< fixed part of f_M,i (scaled): f_M,i = off_f + B_f z_f
  Vector3d off_t;                    ///< fixed part of t_M,i (scaled): t_M,i = off_t + B_t t
  Vector4 h_cone[kCones];            ///< h of each cone
  bool present[kCones];              ///< cone exists
  Vector5 mask_f;                    ///< 1 where a force-block variable is absent
  Vector4 mask_t;                    ///< likewise for the torque block
  Vector5 cost_f;                    ///< cost of the force-block variables
  Vector4 cost_t;                    ///< cost of the torque-block variables
  Matrix63 a_f;                      ///< transformed grasp rows on z_f
  Matrix63 a_t;                      ///< transformed grasp rows on t
  int structure = 0;                 ///< bit code of masks and cones
  Vector6d h_in = Vector6d::Zero();  ///< this solve's applied wrench (SI units)
};

/// The problem data of the whole solve: the effectors and the grasp equalities.
struct ProblemData {
  std::vector<Effector> effectors;
  Eigen::Index n = 0;
  double scale = 1.0;  ///< σ: wrench scale
  int degree = 0;      ///< number of cones
  int rank = 0;        ///< rank of the grasp equalities
  int free_variables = 0;
  Vector6d b = Vector6d::Zero();  ///< transformed right-hand side
  Vector6d row_mask = Vector6d::Zero();
  Matrix6d transform = Matrix6d::Identity();    ///< T with Ã = T A
  Matrix6d untransform = Matrix6d::Identity();  ///< maps original-coordinate y to transformed
  double h_norm = 1.0;  ///< max(1, ‖h‖, ‖b‖) of the residual scaling
  double c_norm = 1.0;  ///< max(1, ‖c‖)
};

/// The variables of a pack's blocks. Absent variables are held at zero.
struct Vars {
  Pack v[kVars];
};
/// One 4-vector per cone slot.
struct Cones {
  Pack c[kSlots][4];
};

/// Problem data of lanes::kWidth blocks: lane l of pack p holds block lanes::kWidth p + l (the
/// force blocks of all effectors in order, then their torque blocks). An absent cone has sign
/// 0, h = e and s = z = e (so W = I); its right-hand sides are zeroed, so it never moves and
/// contributes nothing. A padding lane has every cone absent and every variable absent.
struct LaneData {
  Pack map[2][3][3];  ///< [j][row][col] of map 0 (B_f or B_t) and map 1 (S(r̂) B_f)
  Pack gram[2][6];    ///< lower triangle (00, 10, 11, 20, 21, 22) of M_jᵀ M_j
  Pack sign[kSlots];  ///< σ_k for a present cone, 0 for an absent one
  Pack present[kSlots];
  Pack h_cone[kSlots][4];
  Pack keep[kVars];  ///< 1 for a present variable, 0 for an absent one
  Pack cost_u[2];    ///< cost of the two epigraph variables
  Pack a[6][3];      ///< transformed grasp rows on the head
  bool any[kSlots];  ///< slot k is present in some lane (else every loop skips it)
  bool map_used[2];  ///< map j serves a present cone in some lane
  bool identity[2];  ///< map j is the identity in every lane (products with it are skipped)
};
/// The primal-dual iterate of a pack (the grasp multipliers y are the solver's).
struct LaneIterate {
  Vars x;
  Cones s, z;
};
/// Scaling and factors of the Newton system of a pack.
/// Scaling: W = β (2 v vᵀ − J), v = (w̄ + e)/√(2(w̄₀ + 1)), λ = W z.
/// Factorisation: epigraph variable u_e couples to the head by H_zu, with H_zu / H_uu =
/// coupling[e] and 1 / H_uu = inv_h_uu[e]; l (lower triangle) and inv_d (inverse diagonal)
/// factor the 3 × 3 Schur complement of those scalars, and a_hinv is A times its inverse.
struct LaneFactor {
  Pack beta[kSlots], inv_beta[kSlots];
  Pack s_jnorm2[kSlots], z_jnorm2[kSlots];  ///< sᵀJs, zᵀJz of the scaled iterate
  Cones wbar, v, lambda;
  Pack coupling[2][3];
  Pack inv_h_uu[2];
  Pack l[6];
  Pack inv_d[3];
  Pack a_hinv[6][3];
};
/// Work space of a pack: residuals, directions, right-hand sides.
struct LaneWork {
  Vars r_x, dx, bx, ex, cx;
  Cones r_z, ds, dz, bz, cz, ds_a, dz_a;
  Cones gdx, gcx;  ///< G dx and G cx of the last KKT solve
};
/// Memory of a pack: cold start point, previous solution (for warm start) and best iterate.
struct LaneMemory {
  Vars x0, prev_x, best_x;
  Cones s0, z0, prev_s, prev_z, best_s, best_z;
};
/// Everything the iteration keeps of lanes::kWidth blocks, structure of arrays.
struct Lanes {
  LaneData data;
  LaneIterate iter;
  LaneFactor factor;
  LaneWork work;
  LaneMemory memory;
};

/// What a solve keeps for the next: the previous solution's scale, structure and data, and
/// the start points of this solve.
struct Memory {
  Vector6d y0 = Vector6d::Zero();      ///< cold start multipliers
  Vector6d prev_y = Vector6d::Zero();  ///< previous solution's multipliers (original rows)
  Vector6d best_y = Vector6d::Zero();  ///< multipliers of the best iterate of the run
  double prev_scale = 1.0;
  bool have_previous = false;
  std::vector<int> prev_structure;  ///< per effector; −1 before the first solution
  std::vector<Vector6d> prev_h;     ///< per effector: previous applied wrench (SI units)
};

}  // namespace wb::socp
