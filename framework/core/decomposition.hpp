#pragma once
/// \file
/// The result of one decomposition h = h_M + h_I [Donner2018 eq. 5] with its status.

#include <string>

#include "framework/core/types.hpp"

namespace wb {

/// Outcome of a decomposition. Numerical trouble is a status, never an exception.
enum class Status {
  kOk,             ///< h_M, h_I valid
  kNotApplicable,  ///< the method does not apply to this problem (message says why)
  kFailed,         ///< the method applies but did not produce a certified answer
};

/// Text form used in JSON and the database: "ok", "not_applicable", "failed".
const char* StatusName(Status status);

/// Caller-owned output of `Method::Decompose`. Storage is sized once by `Method::Prepare`, so a
/// decomposition that succeeds performs no heap allocation.
struct Decomposition {
  Wrenches h_M;  ///< manipulation wrench per effector, 6 × n [Donner2018 eq. 5]
  Wrenches h_I;  ///< internal wrench per effector, 6 × n, G h_I = 0 [Donner2018 eq. 6]
  Status status = Status::kOk;
  std::string message;  ///< why, when status ≠ ok (written only on failure paths)

  // Certificates of iterative methods; zero for closed-form ones.
  int iterations = 0;            ///< solver iterations
  double primal_residual = 0.0;  ///< ‖G h_M − G h‖∞ and cone infeasibility
  double dual_residual = 0.0;    ///< KKT stationarity residual
  double duality_gap = 0.0;      ///< relative duality gap; NaN when the solver reports none
  /// Solver that produced the result, for methods with more than one (opt: "ipm" or "ipopt");
  /// empty for the others. Points to a string literal, so setting it never allocates.
  const char* backend = "";
  /// True when the method's configured solver failed and a fallback solver produced the result
  /// (opt: the ipm stalled and Ipopt answered). Such samples are counted and timed apart.
  bool fallback = false;
  /// True when the method's solver started from the previous sample's solution (a warm start;
  /// opt's ipm along a time series), whichever run answered: a failed warm run's cold restart
  /// counts in `iterations` too. Cold starts and closed-form methods leave it false.
  bool warm_started = false;

  /// Method-specific extra outputs (e.g. virtual-linkage tensions); meaning in MethodInfo.
  Eigen::VectorXd auxiliary;

  /// Disagreement the method defines itself, for a method whose own internal wrench is not in
  /// null(G) (the virtual linkage counts every applied moment as internal): F_I and T_I of
  /// Donner2018 eq. 28 on that internal wrench. When `has_own_disagreement`, the measures report
  /// own_F_I, own_T_I as the method's F_I, T_I, and eq. 28 of h_I = h − h_M (which stays in
  /// null(G)) as F_I_nullspace, T_I_nullspace. Cleared by Method::Decompose before DoDecompose.
  bool has_own_disagreement = false;
  double own_F_I = 0.0;  ///< [N], read only when has_own_disagreement
  double own_T_I = 0.0;  ///< [N m], read only when has_own_disagreement

  /// Sizes h_M, h_I to 6 × n and reserves the message buffer. May allocate.
  void Resize(Eigen::Index n) {
    h_M.setZero(6, n);
    h_I.setZero(6, n);
    message.reserve(256);
  }
  /// Marks the result with a non-ok status and a reason.
  void Fail(Status s, const std::string& why) {
    status = s;
    message = why;
  }
};

}  // namespace wb
