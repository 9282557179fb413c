#pragma once
/// \file
/// A primal-dual interior-point solver for exactly the second-order cone program of Donner2018
/// eq. 17–21, written for its structure.
///
/// Conic form (scaled so that the largest applied norm is 1). Per effector i the variables are
/// a force block v_f = (z_f, u_1, u_2) ∈ R⁵ with f_M,i = B_f z_f, and a torque block
/// v_t = (t_M,i, u_3) ∈ R⁴. B_f is I, [r̂ 0 0] (when S(r_i) f_i = 0 but f_i ≠ 0, so (20) is the
/// equality S(r_i) f_M,i = 0) or 0 (f_i = 0: (19) is the equality f_M,i = 0). Likewise t_M,i is
/// fixed to 0 when t_i = 0. Zero-radius balls are therefore equalities eliminated by the
/// parametrisation, never degenerate cones. The cones of effector i are
///   K1: (u_1, f_M,i) ∈ Q⁴,  K2: (u_2, S(r̂_i) f_M,i) ∈ Q⁴,  K3: (u_3, t_M,i) ∈ Q⁴  (epigraphs),
///   B1: (‖f_i‖/2, f_i/2 − f_M,i) ∈ Q⁴                     [Donner2018 eq. 19]
///   B2: (‖S(r̂_i)f_i‖/2, S(r̂_i)f_i/2 − S(r̂_i)f_M,i) ∈ Q⁴   [Donner2018 eq. 20, divided by ‖r_i‖]
///   B3: (‖t_i‖/2, t_i/2 − t_M,i) ∈ Q⁴                     [Donner2018 eq. 21]
/// (x_Mᵀx_M ≤ xᵀx_M is ‖x_M − x/2‖ ≤ ‖x‖/2), the cost is
///   (1−w) u_1 + s w ‖r_i‖ u_2 + w u_3                     [Donner2018 eq. 17]
/// and the only coupling is the six grasp equalities G h_M = G h [Donner2018 eq. 18], which are
/// replaced once per problem by an equivalent set with orthonormal rows (rank-revealing QR and
/// SVD of the 6 × 6 factor), dropping directions that G does not constrain.
///
/// Algorithm: infeasible-start primal-dual path following in the form of Vandenberghe's CVXOPT
/// `coneqp` (linear cost) — Nesterov–Todd scaling, Mehrotra predictor–corrector, least-squares
/// cold start. Each Newton step eliminates ds and dz per cone and each epigraph variable u_k
/// (a scalar coupled to one 3-vector), solves two 3 × 3 Cholesky systems per effector (force
/// and torque) and one 6 × 6 Schur system for the grasp multipliers: O(n) per iteration. Near
/// the optimum, and from the first iteration whose dual residual did not contract with its step,
/// the corrector's solve is followed by iterative refinement of the dual and
/// equality rows of the unreduced KKT system, the rows whose errors accumulate in the residuals
/// (ds comes from the primal equation; the z rows hold by construction, and their computed
/// residual would be rounding noise); the affine predictor only sets the centring parameter and
/// is never refined. A cold run that fails is repeated once with refinement in every
/// iteration. A run stops at the tolerances, or — once an iterate meets the acceptable levels —
/// at the first step that does not improve on the best iterate (the round-off floor). All
/// storage is sized by `Prepare(n)`; `Solve` does not allocate.
///
/// Layout: every effector contributes a force block and a torque block of the same form (a
/// 3-vector head, two epigraph variables, four cone slots) and every block runs the same
/// arithmetic, so the iteration works on packs of lanes::kWidth blocks stored as structures of
/// arrays (`Lanes`), one packed instruction per operation for all of them: the force blocks of
/// all effectors, then their torque blocks (n = 2 fills one pack). Only the 6 × 6 Schur system
/// and the scalar reductions (gap, residual norms, step length) leave the packs. The packed
/// kernels are built for the x86-64 baseline, x86-64-v3 and x86-64-v4 and selected by the
/// CPU's features when the program loads.

#include <vector>

#include "framework/core/types.hpp"
#include "methods/optimization/lane_pack.hpp"
#include "methods/optimization/small_cholesky.hpp"

namespace wb {

/// Settings of the interior-point solver.
struct SocpIpmSettings {
  int s = 0;                ///< includes ‖S(r_i) f_M,i‖ in the cost [Donner2018 eq. 17]
  double w = 0.5;           ///< force/torque weighting in [0, 1) [Donner2018 eq. 17]
  int max_iterations = 60;  ///< iteration limit of one (cold or warm) run
  double feasibility_tolerance = 1e-10;  ///< relative primal and dual residual at exit
  double gap_tolerance = 1e-13;          ///< relative duality gap at exit
  int refinement_steps = 2;  ///< refinement passes of the corrector solve (stop at 1e-13 rel.)
  double warm_blend = 0.0;   ///< weight of the cold start point in a warm start (0: previous only)
  /// Least complementarity margin τ (scaled units) of a warm start: s moves τ / max(1, z₀) and
  /// z moves τ / max(1, s₀) into each cone; τ grows with the relative change of the data since
  /// the previous solution.
  double warm_margin = 1e-5;
  /// Depth per unit relative change of the applied wrenches (max_i ‖Δh_i‖ / σ).
  double warm_margin_per_change = 0.1;
  /// When progress stalls (round-off) before the tolerances are met, the best iterate is
  /// accepted if its residuals and gap are within these. The gap target is far below them
  /// because at a non-strictly complementary optimum (an active ball whose multiplier is zero,
  /// e.g. [Erhart2015 eq. 24] plus a squeeze) the distance to the optimum is O(√gap).
  double acceptable_feasibility = 1e-8;
  double acceptable_gap = 1e-8;
};

/// Outcome of one solve.
enum class SocpStatus {
  kOptimal,         ///< residuals and duality gap below the tolerances
  kMaxIterations,   ///< iteration limit reached without meeting the tolerances
  kNumericalError,  ///< factorisation or step failure
};

/// Certificate of one solve, in the scaled units of the solver (largest applied norm = 1).
struct SocpResult {
  SocpStatus status = SocpStatus::kNumericalError;
  int iterations = 0;            ///< total interior-point iterations (warm + cold restart)
  double primal_residual = 0.0;  ///< max(‖Ax − b‖, ‖Gx + s − h‖) / max(1, ‖b‖, ‖h‖)
  double dual_residual = 0.0;  ///< ‖Gᵀz + Aᵀy + c‖ / max(1, ‖c‖)
  double duality_gap = 0.0;    ///< sᵀz / max(1, |cᵀx|)
  double cost = 0.0;           ///< cᵀx in scaled units
  bool warm_started = false;   ///< the accepted run started from the previous solution
  bool trivial = false;        ///< the feasible set was a single point (no iterations)
};

/// The structured interior-point solver for Donner2018 eq. 17–21.
class SocpIpm {
 public:
  /// Cones per effector: K1, K2, B1, B2 act on the force block, K3, B3 on the torque block.
  static constexpr int kCones = 6;
  /// Cone slots of a block (an effector's force or its torque block, see `Lanes`): 0 the
  /// epigraph cone of the first epigraph variable on map 0, 1 that of the second on map 1, 2
  /// the ball on map 0 and 3 the ball on map 1. Map 0 is B_f or B_t, map 1 is S(r̂) B_f.
  static constexpr int kSlots = 4;
  /// Variables of a block: the 3-vector head (0–2) and two epigraph variables (3, 4).
  static constexpr int kVars = 5;

  /// Sizes all storage for n effectors. May allocate.
  void Prepare(Eigen::Index n);

  /// Solves for positions r and applied wrenches h (3 × n, 6 × n, finite, n == prepared) and
  /// writes h_M (6 × n, preallocated). With `warm` and a stored previous solution of the same
  /// structure, starts from the blend of it with the cold start point and falls back to a cold
  /// restart when that run fails. Does not allocate.
  SocpResult Solve(const Positions& r, const Wrenches& h, const SocpIpmSettings& settings,
                   bool warm, Wrenches* h_M);

  /// Forgets the stored previous solution.
  void ResetWarmStart() { have_previous_ = false; }

 private:
  using Vector4 = Eigen::Vector4d;
  using Vector5 = Eigen::Matrix<double, 5, 1>;
  using Matrix63 = Eigen::Matrix<double, 6, 3>;

  // One effector's problem data (scalar; packed into `Lanes` for the iteration). Every cone k
  // reads its 4-vector as
  //   G_k v = σ_k (v_e(k) or 0, M_map(k) v_head)    (σ_k = −1 for K1, K2, K3; +1 for the balls)
  // with one of three 3 × 3 maps: B_f (K1, B1), S(r̂) B_f (K2, B2) and B_t (K3, B3); e(k) is
  // the epigraph variable of K1, K2, K3. The Newton system is formed from these maps directly.
  struct Effector {
    Matrix3d map[3];         // B_f, S(r̂) B_f, B_t
    Vector3d off_f;          // fixed part of f_M,i (scaled): f_M,i = off_f + B_f z_f
    Vector3d off_t;          // fixed part of t_M,i (scaled): t_M,i = off_t + B_t t
    Vector4 h_cone[kCones];  // h of each cone
    bool present[kCones];    // cone exists
    Vector5 mask_f;          // 1 where a force-block variable is absent
    Vector4 mask_t;
    Vector5 cost_f;
    Vector4 cost_t;
    Matrix63 a_f;       // transformed grasp rows on z_f
    Matrix63 a_t;       // transformed grasp rows on t
    int structure = 0;  // bit code of masks and cones
    int prev_structure = -1;
    Vector6d h_in = Vector6d::Zero();    // this solve's applied wrench (SI units)
    Vector6d prev_h = Vector6d::Zero();  // the previous solution's applied wrench (SI units)
  };

  using Pack = lanes::Pack;
  // Every effector contributes two blocks of the same form to the iteration: its force block
  // (head z_f, epigraph variables u₁, u₂; cones K1, K2, B1, B2) and its torque block (head t,
  // epigraph variable u₃; cones K3, B3 in the slots of K1 and B1, the other two absent). A
  // block has a 3-vector head and two epigraph variables (kVars) and kSlots cone slots.

  // The variables of a pack's blocks. Absent variables are held at zero.
  struct Vars {
    Pack v[kVars];
  };
  // One 4-vector per cone slot.
  struct Cones {
    Pack c[kSlots][4];
  };
  // The data, iterate and work space of lanes::kWidth blocks, structure of arrays: the force
  // blocks of all effectors in order, then their torque blocks, so that lane l of pack p holds
  // block lanes::kWidth p + l. An absent cone has sign 0, h = e and s = z = e (so W = I); its
  // right-hand sides are zeroed, so it never moves and contributes nothing. A padding lane has
  // every cone absent and every variable absent.
  struct Lanes {
    // Problem data.
    Pack map[2][3][3];  // [j][row][col] of map 0 (B_f or B_t) and map 1 (S(r̂) B_f)
    Pack gram[2][6];    // lower triangle (00, 10, 11, 20, 21, 22) of M_jᵀ M_j
    Pack sign[kSlots];  // σ_k for a present cone, 0 for an absent one
    Pack present[kSlots];
    Pack h_cone[kSlots][4];
    Pack keep[kVars];  // 1 for a present variable, 0 for an absent one
    Pack cost_u[2];    // cost of the two epigraph variables
    Pack a[6][3];      // transformed grasp rows on the head
    bool any[kSlots];  // slot k is present in some lane (else every loop skips it)
    bool map_used[2];  // map j serves a present cone in some lane
    bool identity[2];  // map j is the identity in every lane (products with it are skipped)
    // Iterate.
    Vars x;
    Cones s, z;
    // Scaling: W = β (2 v vᵀ − J), v = (w̄ + e)/√(2(w̄₀ + 1)), λ = W z.
    Pack beta[kSlots], inv_beta[kSlots];
    Pack s_jnorm2[kSlots], z_jnorm2[kSlots];  // sᵀJs, zᵀJz of the scaled iterate
    Cones wbar, v, lambda;
    // Factorisation: epigraph variable u_e couples to the head by H_zu, with
    // H_zu / H_uu = coupling[e] and 1 / H_uu = inv_h_uu[e]; l (lower triangle) and inv_d
    // (inverse diagonal) factor the 3 × 3 Schur complement of those scalars, and a_hinv is A
    // times its inverse.
    Pack coupling[2][3];
    Pack inv_h_uu[2];
    Pack l[6];
    Pack inv_d[3];
    Pack a_hinv[6][3];
    // Work: residuals, directions, right-hand sides.
    Vars r_x, dx, bx, ex, cx;
    Cones r_z, ds, dz, bz, cz, ds_a, dz_a;
    Cones gdx, gcx;  // G dx and G cx of the last KKT solve
    // Cold start, previous solution (for warm start) and best iterate.
    Vars x0, prev_x, best_x;
    Cones s0, z0, prev_s, prev_z, best_s, best_z;
  };

  // G_k x for every cone k present in some lane of the pack (0 in the lanes where it is
  // absent); a cone absent from every lane is not written.
  static void ConeProducts(const Lanes& ln, const Vars& x, Cones* out);
  // Adds Σ_k G_kᵀ y_k over the present cones of the pack to x.
  static void AddConeTransposes(const Lanes& ln, const Cones& y, Vars* x);
  // Copies the effectors' force and torque blocks into the packs (and pads the last pack).
  void PackLanes();

  // Sets up the effectors' data; returns false when the input is unusable.
  bool Setup(const Positions& r, const Wrenches& h, const SocpIpmSettings& settings);
  // Sets transform_ (T with orthonormal rows of T A), untransform_, row_mask_ and rank_ from
  // A Aᵀ when A is well conditioned; returns false otherwise.
  bool OrthonormalizeByCholesky(const Matrix6d& gram);
  // The same by rank-revealing QR and SVD, dropping directions that A does not constrain.
  void OrthonormalizeBySvd();
  // One interior-point run from the current iterate; the corrector is refined in every
  // iteration with `refine_always`, else once the relative gap is below 1e-6.
  SocpResult Run(const SocpIpmSettings& settings, bool refine_always);
  // Sets ds of every cone from the direction (dx, dz) and returns the largest step ≤ cap that
  // keeps s + step ds and z + step dz in their cones (with the J-norms of s and z stored by
  // ComputeScaling, so only between it and the next update of the iterate).
  double SlackStepAndMaxStep(double cap);
  // Sets the iterate to the cold start point.
  void StartFromColdPoint();
  void ColdStartPoint();
  void Residuals(double* pres, double* dres, double* gap, double* pcost, double* dcost);
  bool ComputeScaling();
  void SetIdentityScaling();
  bool Factor();
  // Solves the KKT system with right-hand side (bx, by, bz) in the packs into (dx, dy, dz),
  // with iterative refinement.
  void SolveKkt(const Vector6d& by, Vector6d* dy, int refinement_steps);
  // One reduced solve: with `correction`, of (ex, ey, 0) into (cx, cy, cz), else of
  // (bx, by, bz) into (dx, dy, dz).
  void SolveReduced(bool correction, const Vector6d& by, Vector6d* dy);
  void WriteSolution(const Positions& r, const Wrenches& h, bool trivial, Wrenches* h_M) const;

  std::vector<Effector> effectors_;
  std::vector<Lanes> lanes_;
  Eigen::Index n_ = 0;
  double scale_ = 1.0;  // σ: wrench scale
  int degree_ = 0;      // number of cones
  int rank_ = 0;        // rank of the grasp equalities
  int free_variables_ = 0;
  Vector6d b_ = Vector6d::Zero();  // transformed right-hand side
  Vector6d row_mask_ = Vector6d::Zero();
  Matrix6d schur_ = Matrix6d::Zero();
  SmallCholesky<6> schur_llt_;
  Vector6d y_ = Vector6d::Zero(), y0_ = Vector6d::Zero(), prev_y_ = Vector6d::Zero();
  Vector6d r_y_ = Vector6d::Zero();
  Vector6d best_y_ = Vector6d::Zero();
  Matrix6d transform_ = Matrix6d::Identity();    // T with Ã = T A
  Matrix6d untransform_ = Matrix6d::Identity();  // maps original-coordinate y to transformed
  double prev_scale_ = 1.0;
  bool have_previous_ = false;
  double h_norm_ = 1.0, c_norm_ = 1.0;
};

/// Largest α ≥ 0 (capped at `cap`) with x + α d in the second-order cone Q⁴, for x in its
/// interior. Exposed for tests.
double SocMaxStep(const Eigen::Vector4d& x, const Eigen::Vector4d& d, double cap);

}  // namespace wb
