#include "framework/method.hpp"

#include <string>

namespace wb {
namespace {

bool AllFinite(const Problem& p) {
  if (!p.r.allFinite() || !p.h.allFinite()) return false;
  if (p.mass.size() > 0 && !p.mass.allFinite()) return false;
  if (p.rotational_inertia.size() > 0 && !p.rotational_inertia.allFinite()) return false;
  if (p.commanded_acceleration.size() > 0 && !p.commanded_acceleration.allFinite()) return false;
  return p.linear_velocity.allFinite() && p.angular_velocity.allFinite();
}

}  // namespace

void Method::Prepare(Eigen::Index n) {
  DoPrepare(n);
  prepared_n_ = n;
}

Status Method::Decompose(const Problem& p, Decomposition* out) {
  const Eigen::Index n = p.n();
  if (out->h_M.cols() != n || out->h_I.cols() != n) out->Resize(n);
  out->status = Status::kOk;
  out->message.clear();
  out->iterations = 0;
  out->primal_residual = out->dual_residual = out->duality_gap = 0.0;
  out->has_own_disagreement = false;
  out->backend = "";
  out->fallback = false;
  out->warm_started = false;

  const Capabilities& caps = info_.capabilities;
  if (n < 1 || p.h.cols() != n) {
    out->Fail(Status::kFailed,
              "positions and wrenches must have the same number n >= 1 of "
              "effectors");
  } else if (!AllFinite(p)) {
    out->Fail(Status::kFailed, "input holds NaN or Inf");
  } else if (n > caps.max_effectors && !caps.limit_note.empty()) {
    // Refused before Prepare(n), which may allocate what the cost names.
    out->Fail(Status::kNotApplicable, info_.id + ": n = " + std::to_string(n) +
                                          " effectors is beyond its limit of " +
                                          std::to_string(caps.max_effectors) + " (cost " +
                                          caps.cost + "; " + caps.limit_note + ")");
  } else if (n < caps.min_effectors || n > caps.max_effectors) {
    out->Fail(Status::kNotApplicable,
              info_.id + " applies to " + std::to_string(caps.min_effectors) + ".." +
                  (caps.max_effectors == INT_MAX ? std::string("any")
                                                 : std::to_string(caps.max_effectors)) +
                  " effectors, got " + std::to_string(n));
  } else if (caps.needs_inertias && !p.has_inertias()) {
    out->Fail(Status::kNotApplicable,
              info_.id + " needs each effector's 'mass' and 'rotational_inertia'");
  } else if (caps.needs_commanded_acceleration && !p.has_commanded_acceleration()) {
    out->Fail(Status::kNotApplicable, info_.id + " needs each effector's 'commanded_acceleration'");
  } else if (caps.needs_twist && !p.has_twist) {
    out->Fail(Status::kNotApplicable, info_.id + " needs the object's 'angular_velocity'");
  }
  if (out->status != Status::kOk) {
    out->h_M.setZero();
    out->h_I.setZero();
    return out->status;
  }

  if (n != prepared_n_) Prepare(n);
  DoDecompose(p, out);
  if (out->status == Status::kOk && !out->h_M.allFinite()) {
    out->Fail(Status::kFailed, "non-finite result");
  }
  if (out->status != Status::kOk) {
    out->h_I.setZero();
    return out->status;
  }
  out->h_I.noalias() = p.h - out->h_M;  // [Donner2018 eq. 5]
  return out->status;
}

std::map<std::string, std::string> Method::EffectiveParams() {
  return wb::EffectiveParams([this](ParamVisitor& v) { VisitParams(v); });
}

}  // namespace wb
