#include "methods/optimization/opt_method.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "framework/core/error.hpp"
#include "framework/core/measures.hpp"
#include "methods/optimization/plausible_problem.hpp"

namespace wb {

void OptMethod::Params::Visit(ParamVisitor& v) {
  v.Integer("s", &s, "1 includes the force-induced torques |S(r_i) f_M,i| in J (Donner2018 eq. 17)",
            0, 1);
  v.Real("w", &w, "weighting between force and torque norms, in [0, 1) (Donner2018 eq. 17)", "",
         UpperOpen(0.0, 1.0));
  v.Choice("backend", &backend,
           "solver: ipm (own structured interior-point method) or ipopt (smoothed NLP)",
           {"ipm", "ipopt"});
  v.Choice("fallback", &fallback,
           "what solves a sample the ipm backend fails on (rare numerical stalls): ipopt or none",
           {"ipopt", "none"});
  v.Integer("max_iterations", &max_iterations, "ipm iteration limit per run", 1, 1000);
  v.Real("feasibility_tolerance", &feasibility_tolerance,
         "ipm: relative primal and dual residual at convergence", "", 1e-15, 1e-3);
  v.Real("gap_tolerance", &gap_tolerance, "ipm: relative duality gap at convergence", "", 1e-15,
         1e-3);
  v.Real("warm_blend", &warm_blend,
         "ipm warm start: weight of the cold start point blended with the previous solution", "",
         0.0, 1.0);
  v.Real("warm_margin", &warm_margin,
         "ipm warm start: depth by which s and z are moved into their cones (scaled units)", "",
         0.0, 1.0);
  v.Real("ipopt_smoothing", &ipopt_smoothing,
         "ipopt: epsilon of sqrt(|y|^2 + eps^2), relative to the largest applied norm", "", 0.0,
         1e-2);
  v.Real("ipopt_tolerance", &ipopt_tolerance, "ipopt: tol, constr_viol_tol, dual/compl tolerance",
         "", 1e-15, 1e-3);
  v.Real("certificate_tolerance", &certificate_tolerance,
         "largest violation of (18)-(21), relative to the largest applied norm, reported as ok", "",
         1e-15, 1e-3);
}

MethodInfo OptMethod::StaticInfo() { return InfoFor(Params{}); }

MethodInfo OptMethod::InfoFor(const Params& params) {
  MethodInfo info;
  info.id = "opt";
  info.display_name = "Physically plausible convex decomposition";
  info.citation = "Donner2018 Sec. III, eq. 17-21";
  info.summary =
      "minimum-norm manipulation wrench under the plausibility balls (19)-(21), solved as an SOCP";
  info.capabilities.iterative = true;
  // The ipopt backend allocates inside Ipopt and is far too slow for per-sample use (the ipm
  // allocates only in the rare ipopt fallback).
  info.capabilities.allocation_free = params.backend == "ipm";
  info.capabilities.time_series = params.backend == "ipm";
  if (params.backend == "ipopt") {
    info.capabilities.cost = "Ipopt on the smoothed problem, superlinear in n";
    info.capabilities.max_effectors = kIpoptMaxEffectors;
    info.capabilities.limit_note = kIpoptLimitNote;
  } else {
    info.capabilities.cost =
        "O(n) time and memory per ipm iteration, 15-60 iterations (the Ipopt fallback only up "
        "to n = " +
        std::to_string(kIpoptMaxEffectors) + ")";
    info.capabilities.max_effectors = 2000;
    info.capabilities.limit_note =
        "measured 0.14-0.25 s at n = 1000, 0.5 s and 42 MB at n = 3000, 1.3-15 s at n = 5000";
  }
  info.invariance_note =
      "rotation and permutation invariant up to the choice within a non-unique optimal set "
      "(Donner2018 Sec. III-A: e.g. n > 2 point masses); the ipm returns a central point of it";
  return info;
}

OptMethod::OptMethod(const Params& params) : Method(InfoFor(params)), params_(params) {
  RequireValidParams(params_);
  if (params_.backend == "ipopt" || params_.fallback == "ipopt") {
    ipopt_ = std::make_unique<IpoptBackend>();
  }
}

OptMethod::~OptMethod() = default;

void OptMethod::SetWarmStart(bool enabled) {
  warm_ = enabled;
  if (!enabled) ipm_.ResetWarmStart();
}

void OptMethod::DoPrepare(Eigen::Index n) { ipm_.Prepare(n); }

void OptMethod::DoDecompose(const Problem& p, Decomposition* out) {
  const Eigen::Index n = p.n();
  const double sigma = WrenchScale(p.r, p.h);  // the scale of every tolerance
  if (!std::isfinite(sigma)) {
    out->Fail(Status::kFailed, "applied wrench too large to represent (overflow)");
    return;
  }

  bool used_ipopt = params_.backend == "ipopt";
  if (!used_ipopt) {
    if (!SolveWithIpm(p, out)) {
      // The ipm stalls numerically on rare degenerate samples (both balls of an effector
      // active with vanishing multipliers); Ipopt, independent of it, answers those, and the
      // certificate below checks its answer like any other.
      if (params_.fallback != "ipopt") return;
      if (n > kIpoptMaxEffectors) {
        out->message +=
            " (the Ipopt fallback is not tried above n = " + std::to_string(kIpoptMaxEffectors) +
            ": " + kIpoptLimitNote + ")";
        return;
      }
      const int ipm_iterations = out->iterations;
      used_ipopt = true;
      out->fallback = true;
      if (!SolveWithIpopt(p, out)) return;
      out->iterations += ipm_iterations;
    }
  } else if (!SolveWithIpopt(p, out)) {
    return;
  }

  // Independent certificate in SI units: (18) and (19)–(21) hold to the tolerance.
  const double worst = CertificateViolation(p.r, p.h, out->h_M);
  if (used_ipopt) out->primal_residual = sigma > 0.0 ? worst / sigma : worst;
  if (!(worst <= params_.certificate_tolerance * sigma)) {
    out->Fail(Status::kFailed, "solution violates (18)-(21) beyond certificate_tolerance");
  }
}

bool OptMethod::SolveWithIpm(const Problem& p, Decomposition* out) {
  SocpIpmSettings settings;
  settings.cost = params_.Weights();
  settings.max_iterations = params_.max_iterations;
  settings.feasibility_tolerance = params_.feasibility_tolerance;
  settings.gap_tolerance = params_.gap_tolerance;
  settings.warm_blend = params_.warm_blend;
  settings.warm_margin = params_.warm_margin;
  const SocpResult res = ipm_.Solve(p.r, p.h, settings, warm_, &out->h_M);
  out->backend = "ipm";
  out->iterations = res.iterations;
  out->warm_started = res.warm_tried;
  out->primal_residual = res.primal_residual;
  out->dual_residual = res.dual_residual;
  out->duality_gap = res.duality_gap;
  if (res.status == SocpStatus::kMaxIterations) {
    out->Fail(Status::kFailed, "ipm: iteration limit reached before the tolerances were met");
    return false;
  }
  if (res.status == SocpStatus::kNumericalError) {
    out->Fail(Status::kFailed, "ipm: numerical failure (loss of cone interior)");
    return false;
  }
  return true;
}

bool OptMethod::SolveWithIpopt(const Problem& p, Decomposition* out) {
  IpoptBackendSettings settings;
  settings.cost = params_.Weights();
  settings.smoothing = params_.ipopt_smoothing;
  settings.tolerance = params_.ipopt_tolerance;
  const IpoptBackendResult res = ipopt_->Solve(p.r, p.h, settings, &out->h_M);
  out->backend = "ipopt";
  out->iterations = res.iterations;
  out->dual_residual = res.dual_residual;
  // Ipopt solves the smoothed NLP and reports no duality gap of eq. 17–21: NaN says "not
  // certified by a gap" (stored as NULL), where 0 would claim an exact optimum.
  out->duality_gap = std::numeric_limits<double>::quiet_NaN();
  if (!res.success) {
    out->Fail(Status::kFailed, "ipopt: " + res.message);
    return false;
  }
  // A fallback answer replaces the failed ipm run's status and message.
  out->status = Status::kOk;
  out->message.clear();
  return true;
}

}  // namespace wb
