#pragma once
/// \file
/// The interior-point solver behind SocpIpm (socp_ipm.hpp), by stage: setup and packing of the
/// problem (socp_setup.cpp), the Newton system (socp_kkt.cpp), the start points
/// (socp_start.cpp), the iteration (socp_driver.cpp) and the solve with its warm start
/// (socp_ipm.cpp). Internal to the solver; not installed.
///
/// The functions marked WB_LANES_MULTIVERSION are compiled for each x86-64 level and selected
/// when the program loads (detail/lane_pack.hpp); a call between two of them in one translation
/// unit goes to the same level's version directly.

#include "methods/optimization/detail/socp_workspace.hpp"
#include "methods/optimization/socp_ipm.hpp"

namespace wb::socp {

/// The solver's state and stages (see the file comment of socp_ipm.hpp for the algorithm).
class Solver {
 public:
  /// Sizes all storage for n effectors. May allocate.
  void Prepare(Eigen::Index n);
  /// SocpIpm::Solve.
  SocpResult Solve(const Positions& r, const Wrenches& h, const SocpIpmSettings& settings,
                   bool warm, Wrenches* h_M);
  /// Forgets the stored previous solution.
  void ResetWarmStart() { memory_.have_previous = false; }

 private:
  // The ranking of the iterates of one run (see Run).
  struct BestIterate {
    SocpResult result;
    double merit = 0.0;
    bool acceptable = false;
    bool is_current = false;  // the best iterate is the current one (not yet copied)
  };

  // --- Setup (socp_setup.cpp) ---
  // Sets up the effectors' data; returns false when the input is unusable.
  bool Setup(const Positions& r, const Wrenches& h, const SocpIpmSettings& settings);
  // One effector's maps, cones, cost, masks and grasp rows [Donner2018 eq. 17–21]; adds its
  // grasp rows to `gram` and its right-hand side to `b_raw`. Always inlined into Setup.
  [[gnu::always_inline]] inline void SetupEffector(Eigen::Index i, const Positions& r,
                                                   const Wrenches& h, double w, int s,
                                                   bool forces_collapsed, bool torques_collapsed,
                                                   Vector6d* b_raw, Matrix6d* gram);
  // Its cost, absent variables, structure code and grasp rows. Always inlined into Setup.
  [[gnu::always_inline]] inline void SetupEffectorRows(const Vector3d& ri, const Vector3d& a,
                                                       const Vector3d& c, double rn, bool line,
                                                       double w, Effector* ef, Vector6d* b_raw,
                                                       Matrix6d* gram);
  // Sets transform (T with orthonormal rows of T A), untransform, row_mask and rank from
  // A Aᵀ when A is well conditioned; returns false otherwise.
  bool OrthonormalizeByCholesky(const Matrix6d& gram);
  // The same by rank-revealing QR and SVD, dropping directions that A does not constrain.
  void OrthonormalizeBySvd();
  // Copies the effectors' force and torque blocks into the packs (and pads the last pack).
  void PackLanes();

  // --- Newton system (socp_kkt.cpp) ---
  bool ComputeScaling();
  bool Factor();
  // Solves the KKT system with right-hand side (bx, by, bz) in the packs into (dx, dy, dz),
  // with iterative refinement.
  void SolveKkt(const Vector6d& by, Vector6d* dy, int refinement_steps);
  // One reduced solve: with `correction`, of (ex, ey, 0) into (cx, cy, cz), else of
  // (bx, by, bz) into (dx, dy, dz).
  void SolveReduced(bool correction, const Vector6d& by, Vector6d* dy);

  // --- Start points (socp_start.cpp) ---
  void SetIdentityScaling();
  // Computes the cold start point (x0, y0, s0, z0).
  void ColdStartPoint();
  // Sets the iterate to the cold start point.
  void StartFromColdPoint();
  // Sets the iterate to the previous solution, blended with the cold start point and moved
  // into the cones (see its comment), with the margin τ of the settings or, when
  // `margin` > 0, that margin. Sets warm_.
  void StartFromPrevious(const SocpIpmSettings& settings, double margin);
  // Its slacks s = h − G x (after the equality correction `eq` of x) and multipliers, with
  // warm_'s largest multiplier and centring margin. Always inlined into StartFromPrevious.
  [[gnu::always_inline]] inline void WarmSlacks(double theta, const Pack* eq);
  // Its balanced margins τ / max(1, z₀) and τ / max(1, s₀). Always inlined into it.
  [[gnu::always_inline]] inline void MoveIntoCones(double tau);

  // --- Iteration (socp_driver.cpp) ---
  // How Run starts: whether the corrector is refined in every iteration (else once the
  // relative gap is below 1e-6 or the dual residual drifted), the shortest acceptable first
  // step (a shorter one ends the run at once with first_step_short set; 0: any), and whether
  // the step goes 0.95 + 0.04 α_last of the way to the boundary after a step α_last (SDPT3's
  // rule) rather than 0.99 (see RunWarm).
  struct RunMode {
    bool refine_always = false;
    double first_step_floor = 0.0;
    bool cautious_steps = false;
  };
  // One interior-point run from the current iterate.
  SocpResult Run(const SocpIpmSettings& settings, const RunMode& mode);
  // The warm run, restarted once with a deeper margin when its first step was short (see
  // SocpIpmSettings::warm_probe_step).
  SocpResult RunWarm(const SocpIpmSettings& settings);
  void Residuals(double* pres, double* dres, double* gap, double* pcost, double* dcost);
  // Sets ds of every cone from the direction (dx, dz) and returns the largest step ≤ cap that
  // keeps s + step ds and z + step dz in their cones (with the J-norms of s and z stored by
  // ComputeScaling, so only between it and the next update of the iterate).
  double SlackStepAndMaxStep(double cap);
  // The steps of one iteration of Run, always inlined into it.
  // Ranks `res` against the best iterate so far and remembers the iterate when it is better;
  // returns its merit.
  [[gnu::always_inline]] inline double TrackBest(const SocpResult& res,
                                                 const SocpIpmSettings& settings,
                                                 BestIterate* best);
  // Copies the best iterate when it is acceptable and the current one, which the next step
  // leaves. Always inlined into Run.
  [[gnu::always_inline]] inline void SaveBestIfLeaving(BestIterate* best);
  // On a stall, the best iterate (restored) when it is acceptable, else `res`.
  [[gnu::always_inline]] inline SocpResult Finish(const SocpResult& res,
                                                  const SocpIpmSettings& settings,
                                                  BestIterate* best);
  // The affine scaling direction; returns Mehrotra's centring parameter σ.
  [[gnu::always_inline]] inline double Predictor(double gap, Vector6d* dy);
  // The combined direction with centring σ μ, refined `refinement_steps` times.
  [[gnu::always_inline]] inline void Corrector(double centring, int refinement_steps, Vector6d* dy);
  // x, y, s, z += step (dx, dy, ds, dz).
  [[gnu::always_inline]] inline void TakeStep(double step, const Vector6d& dy);

  // --- Solution (socp_ipm.cpp) ---
  // Remembers the solution for the next warm start. Always inlined into Solve (its product
  // with Tᵀ rounds as the multiversioned Solve's arithmetic does).
  [[gnu::always_inline]] inline void RememberSolution();
  void WriteSolution(const Wrenches& h, bool trivial, Wrenches* h_M) const;

  ProblemData data_;
  std::vector<Lanes> lanes_;
  Vector6d y_ = Vector6d::Zero();  // iterate: the grasp multipliers
  // Factor: the 6 × 6 Schur system of the grasp multipliers.
  Matrix6d schur_ = Matrix6d::Zero();
  SmallCholesky<6> schur_llt_;
  Vector6d r_y_ = Vector6d::Zero();  // work: residual of the grasp equalities
  Memory memory_;
  // What StartFromPrevious found: its margin τ, the largest multiplier z₀ of the previous
  // solution, and the margin that would centre the cone pushed out farthest (see
  // SocpIpmSettings::warm_retry_margin_max).
  struct WarmStart {
    double margin = 0.0;
    double largest_multiplier = 0.0;
    double centring_margin = 0.0;
  } warm_;
  bool first_step_short_ = false;  // the last Run ended on a first step below its floor
};

}  // namespace wb::socp
