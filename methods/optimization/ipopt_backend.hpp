#pragma once
/// \file
/// The `ipopt` backend of `opt`: Donner2018 eq. 17–21 as a smooth NLP for Ipopt (Wächter &
/// Biegler, Math. Program. 106:25–57, 2006), the independent cross-check of the `ipm` backend.
///
/// Deviation: each norm in eq. 17 is smoothed as √(‖y‖² + ε²) (the squared-epigraph form fails
/// at zero norms); the balls (19)–(21) are the paper's quadratic inequalities
/// x_Mᵀx_M − xᵀx_M ≤ 0. With ε > 0 the smoothed optimum x_ε satisfies
/// J(x_ε) ≤ J* + m ε (m = number of norms), so costs evaluated with exact norms agree with the
/// conic optimum to O(m ε). Zero-radius balls are equalities: a zero f_i or t_i fixes the
/// variable, S(r_i) f_i = 0 with r_i ≠ 0 restricts f_M,i to the line of r_i. Ipopt headers stay
/// inside the .cpp file.

#include <memory>
#include <string>

#include "framework/core/measures.hpp"
#include "framework/core/types.hpp"

namespace wb {

/// Settings of the Ipopt backend.
struct IpoptBackendSettings {
  CostWeights cost;         ///< s and w of the cost [Donner2018 eq. 17]
  double smoothing = 1e-9;  ///< ε relative to the wrench scale
  double tolerance = 1e-11;  ///< Ipopt `tol` and `constr_viol_tol` (scaled units)
  int max_iterations = 1000;  ///< Ipopt `max_iter`
};

/// Outcome of one Ipopt solve.
struct IpoptBackendResult {
  bool success = false;          ///< Ipopt reported Solve_Succeeded
  int iterations = 0;            ///< Ipopt iterations
  double primal_residual = 0.0;  ///< max constraint violation (scaled units)
  double dual_residual = 0.0;    ///< Ipopt's dual infeasibility (scaled units)
  std::string message;           ///< Ipopt's status when not successful
};

/// Solves Donner2018 eq. 17–21 with Ipopt. Allocates (not for time-critical use).
class IpoptBackend {
 public:
  IpoptBackend();
  ~IpoptBackend();
  IpoptBackend(const IpoptBackend&) = delete;
  IpoptBackend& operator=(const IpoptBackend&) = delete;

  /// Solves for positions r and wrenches h (3 × n, 6 × n, finite) into h_M (6 × n).
  IpoptBackendResult Solve(const Positions& r, const Wrenches& h,
                           const IpoptBackendSettings& settings, Wrenches* h_M);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wb
