/// \file
/// The solve of the interior-point solver (socp_ipm.hpp): setup, the trivial cases, the warm
/// run and its cold fallbacks, and the solution in SI units.
#include "methods/optimization/socp_ipm.hpp"

#include <algorithm>
#include <cmath>

#include "methods/optimization/detail/socp_kernels.hpp"
#include "methods/optimization/detail/socp_solver.hpp"

namespace wb {
namespace {

using Vector4 = Eigen::Vector4d;

// J-inner product xᵀ J y with J = diag(1, −1, −1, −1).
inline double JDot(const Vector4& a, const Vector4& b) {
  return a(0) * b(0) - a.tail<3>().dot(b.tail<3>());
}

// SocMaxStep for x in the interior with c = xᵀ J x known.
inline double SocMaxStepKnown(const Vector4& x, double c, const Vector4& d, double cap) {
  const double a = JDot(d, d);
  const double b = JDot(x, d);
  if (a >= 0.0 && b >= 0.0) return cap;  // q grows for α > 0
  const double disc = b * b - a * c;
  if (!(disc >= 0.0)) return cap;  // a > 0, b < 0 and no real root
  const double root = std::sqrt(disc);
  const double alpha = b < 0.0 ? c / (root - b) : (b + root) / (-a);
  return std::min(cap, alpha);
}
}  // namespace

double SocMaxStep(const Eigen::Vector4d& x, const Eigen::Vector4d& d, double cap) {
  // x + α d leaves Q⁴ at the smallest positive root of q(α) = a α² + 2 b α + c, the
  // J-norm of x + α d (c > 0 inside; the path cannot reach the other nappe without passing
  // the apex, where q = 0 too). Each root is taken in the form without cancellation.
  const double c = JDot(x, x);
  if (!(c > 0.0) || !(x(0) > 0.0)) return 0.0;
  return SocMaxStepKnown(x, c, d, cap);
}

SocpIpm::SocpIpm() : solver_(std::make_unique<socp::Solver>()) {}
SocpIpm::~SocpIpm() = default;
SocpIpm::SocpIpm(SocpIpm&&) noexcept = default;
SocpIpm& SocpIpm::operator=(SocpIpm&&) noexcept = default;

void SocpIpm::Prepare(Eigen::Index n) { solver_->Prepare(n); }

SocpResult SocpIpm::Solve(const Positions& r, const Wrenches& h, const SocpIpmSettings& settings,
                          bool warm, Wrenches* h_M) {
  return solver_->Solve(r, h, settings, warm, h_M);
}

void SocpIpm::ResetWarmStart() { solver_->ResetWarmStart(); }

namespace socp {

void Solver::WriteSolution(const Wrenches& h, bool trivial, Wrenches* h_M) const {
  for (Eigen::Index i = 0; i < data_.n; ++i) {
    const Effector& bl = data_.effectors[static_cast<size_t>(i)];
    if (trivial) {
      // The unique feasible point: h itself (its free parts are fixed by (18)).
      h_M->col(i) = h.col(i);
    } else {
      // The heads of block i (force) and block n + i (torque).
      const Eigen::Index qt = data_.n + i;
      const Lanes& lf = lanes_[static_cast<size_t>(i / lanes::kWidth)];
      const Lanes& lt = lanes_[static_cast<size_t>(qt / lanes::kWidth)];
      const int l = static_cast<int>(i % lanes::kWidth);
      const int m = static_cast<int>(qt % lanes::kWidth);
      const Vector3d f(lf.iter.x.v[0][l], lf.iter.x.v[1][l], lf.iter.x.v[2][l]);
      const Vector3d t(lt.iter.x.v[0][m], lt.iter.x.v[1][m], lt.iter.x.v[2][m]);
      h_M->col(i).head<3>() = data_.scale * (bl.off_f + bl.map[0] * f);
      h_M->col(i).tail<3>() = data_.scale * (bl.off_t + bl.map[2] * t);
    }
  }
}

[[gnu::always_inline]] inline void Solver::RememberSolution() {
  memory_.prev_scale = data_.scale;
  memory_.prev_y = data_.transform.transpose() * y_;
  for (Lanes& ln : lanes_) {
    ln.memory.prev_x = ln.iter.x;
    ln.memory.prev_s = ln.iter.s;
    ln.memory.prev_z = ln.iter.z;
  }
  for (size_t i = 0; i < data_.effectors.size(); ++i) {
    memory_.prev_structure[i] = data_.effectors[i].structure;
    memory_.prev_h[i] = data_.effectors[i].h_in;
  }
  memory_.have_previous = true;
}

SocpResult Solver::RunWarm(const SocpIpmSettings& settings) {
  StartFromPrevious(settings, 0.0);
  // Large multipliers: refine from the start, probe the first step (SocpIpmSettings::
  // warm_refine_multiplier, warm_probe_step) and step cautiously (RunMode::cautious_steps:
  // an iterate left 1 % from the boundary of a ball whose multiplier is 1e4–1e6 is soon off
  // the central path; measured with scripts/opt_studies.sh, 0.1–0.4 fewer iterations per
  // sample in cooperative_arms g2/g3, beam squeeze and ur5_plate g2/g3, the other cells
  // unchanged). With multipliers of order 1 a short first step is soon made up for, and a
  // restart would only lose it.
  const bool large = warm_.largest_multiplier > settings.warm_refine_multiplier;
  SocpResult res = Run(settings, RunMode{large, large ? settings.warm_probe_step : 0.0, large});
  if (first_step_short_) {
    // The start was off the central path: once more, deeper into the cones. The probe's
    // iteration counts.
    const double margin = std::min(settings.warm_retry_margin_max,
                                   std::max(100.0 * warm_.margin, 3.0 * warm_.centring_margin));
    StartFromPrevious(settings, margin);
    const int probe_iterations = res.iterations;
    res = Run(settings, RunMode{true, 0.0, true});
    res.iterations += probe_iterations;
  }
  res.warm_started = true;
  return res;
}

WB_LANES_MULTIVERSION SocpResult Solver::Solve(const Positions& r, const Wrenches& h,
                                               const SocpIpmSettings& settings, bool warm,
                                               Wrenches* h_M) {
  SocpResult res;
  if (!Setup(r, h, settings)) {
    // All applied norms zero: h_M = 0 is the only feasible point.
    h_M->setZero();
    res.status = SocpStatus::kOptimal;
    res.trivial = true;
    memory_.have_previous = false;
    return res;
  }
  if (data_.free_variables == data_.rank || data_.degree == 0) {
    // (18) leaves no freedom: the projected applied wrench is the unique feasible point (e.g.
    // n = 1, or every effector but one fixed by a zero ball) and thus optimal.
    WriteSolution(h, true, h_M);
    res.status = SocpStatus::kOptimal;
    res.trivial = true;
    memory_.have_previous = false;
    return res;
  }
  PackLanes();

  bool use_warm = warm && memory_.have_previous;
  for (size_t i = 0; use_warm && i < data_.effectors.size(); ++i) {
    if (data_.effectors[i].structure != memory_.prev_structure[i]) use_warm = false;
  }
  // The cold start point costs one factorisation and two KKT solves: computed only when a
  // run starts from it or blends it in.
  bool have_cold_start = false;
  if (!use_warm || settings.warm_blend > 0.0) {
    ColdStartPoint();
    have_cold_start = true;
  }
  int iterations = 0;
  if (use_warm) res = RunWarm(settings);
  if (!use_warm || res.status != SocpStatus::kOptimal) {
    iterations = use_warm ? res.iterations : 0;  // the failed warm run's share
    if (!have_cold_start) ColdStartPoint();
    // A cold run refines the corrector only near the optimum; if that fails, one more cold
    // run refines every solve (the KKT system of badly scaled costs, e.g. w → 1, is
    // ill-conditioned from the start).
    for (const bool refine_always : {false, true}) {
      StartFromColdPoint();
      res = Run(settings, RunMode{refine_always, 0.0});
      res.warm_started = false;
      iterations += res.iterations;
      if (res.status == SocpStatus::kOptimal) break;
    }
    res.iterations = iterations;
  }
  res.warm_tried = use_warm;
  WriteSolution(h, false, h_M);
  if (res.status == SocpStatus::kOptimal) {
    RememberSolution();
  } else {
    memory_.have_previous = false;
  }
  return res;
}

}  // namespace socp
}  // namespace wb
