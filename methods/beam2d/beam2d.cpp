#include "methods/beam2d/beam2d.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

namespace wb {
namespace {

using V2 = Eigen::Vector2d;

/// Relative tolerance of the feasibility tests of the candidate points and of the case labels.
constexpr double kRelTol = 1e-9;
/// Relative tolerance of the planarity test of the input.
constexpr double kPlanarTol = 1e-9;

/// a × b = a_x b_y − a_y b_x (z-component of the 3-D cross product).
double Cross(const V2& a, const V2& b) { return a.x() * b.y() - a.y() * b.x(); }
/// Perp(a) · x = a × x.
V2 Perp(const V2& a) { return V2(-a.y(), a.x()); }
double Sign(double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }

struct Disk {
  V2 c;
  double rho;
};
/// lo ≤ g·x ≤ hi; inactive when g = 0 (r_i = 0: no force-induced torque, no constraint).
struct Strip {
  V2 g;
  double lo;
  double hi;
  bool active;
  double slack = 0.0;  // tol ‖g‖: the length tolerance in units of g·x
};

/// F = D_1 ∩ D_2 ∩ S_1 ∩ S_2 in x = f_M,1 coordinates [Donner2018 eq. 18–20].
struct FeasibleSet {
  Disk disk[2];
  Strip strip[2];
  double tol = 0.0;  // length tolerance [N]

  bool Contains(const V2& x) const {
    for (const Disk& d : disk) {
      // ‖x − c‖ > ρ + tol, compared squared (both sides are nonnegative).
      const double reach = d.rho + tol;
      if ((x - d.c).squaredNorm() > reach * reach) return false;
    }
    for (const Strip& s : strip) {
      if (!s.active) continue;
      const double v = s.g.dot(x);
      if (v < s.lo - s.slack || v > s.hi + s.slack) return false;
    }
    return true;
  }
};

/// Candidate optima of a linear function over F (see the file comment of beam2d.hpp).
struct Candidates {
  std::array<V2, 32> x;
  int size = 0;
  void Add(const V2& p) {
    if (size < static_cast<int>(x.size())) x[static_cast<size_t>(size++)] = p;
  }
};

/// A line g·x = b of a strip, with ‖g‖², ‖g‖ and the unit direction along it.
struct Line {
  V2 g;
  double b;
  double g2;
  double g_norm;
  V2 dir;
};

void AddCircleLine(const Disk& d, const Line& line, double tol, Candidates* out) {
  const V2& g = line.g;
  const double g2 = line.g2;
  const double off = (line.b - g.dot(d.c)) / g2;
  const V2 foot = d.c + off * g;
  const double h2 = d.rho * d.rho - off * off * g2;
  if (h2 < -tol * tol - 2.0 * tol * d.rho) return;
  const double h = std::sqrt(std::max(h2, 0.0));
  out->Add(foot + h * line.dir);
  out->Add(foot - h * line.dir);
}

void AddCircleCircle(const Disk& a, const Disk& b, double tol, Candidates* out) {
  const V2 ab = b.c - a.c;
  const double dist = ab.norm();
  if (!(dist > tol)) return;  // concentric: the extreme points cover it
  if (dist > a.rho + b.rho + tol || dist < std::abs(a.rho - b.rho) - tol) return;
  const double along = (a.rho * a.rho - b.rho * b.rho + dist * dist) / (2.0 * dist);
  const double h = std::sqrt(std::max(a.rho * a.rho - along * along, 0.0));
  const V2 base = a.c + along / dist * ab;
  const V2 dir = Perp(ab) / dist;
  out->Add(base + h * dir);
  out->Add(base - h * dir);
}

/// Lines of the strips: g·x = lo and g·x = hi of each active strip.
int StripLines(const FeasibleSet& fs, std::array<Line, 4>* lines) {
  int k = 0;
  for (const Strip& s : fs.strip) {
    if (!s.active) continue;
    const double g2 = s.g.squaredNorm();
    const double g_norm = std::sqrt(g2);  // = s.g.norm()
    const V2 dir = Perp(s.g) / g_norm;
    (*lines)[static_cast<size_t>(k++)] = {s.g, s.lo, g2, g_norm, dir};
    (*lines)[static_cast<size_t>(k++)] = {s.g, s.hi, g2, g_norm, dir};
  }
  return k;
}

/// Enumerates the candidate points for maximising/minimising c·x over F.
Candidates EnumerateCandidates(const FeasibleSet& fs, const V2& c) {
  Candidates cand;
  const V2 c_hat = c.normalized();
  for (const Disk& d : fs.disk) {
    cand.Add(d.c + d.rho * c_hat);
    cand.Add(d.c - d.rho * c_hat);
  }
  AddCircleCircle(fs.disk[0], fs.disk[1], fs.tol, &cand);
  std::array<Line, 4> line;
  const int lines = StripLines(fs, &line);
  for (int k = 0; k < lines; ++k) {
    for (const Disk& d : fs.disk) AddCircleLine(d, line[static_cast<size_t>(k)], fs.tol, &cand);
  }
  for (int k = 0; k < lines; ++k) {
    for (int m = k + 1; m < lines; ++m) {
      const Line& l1 = line[static_cast<size_t>(k)];
      const Line& l2 = line[static_cast<size_t>(m)];
      const V2& g1 = l1.g;
      const V2& g2 = l2.g;
      const double det = Cross(g1, g2);
      if (!(std::abs(det) > 1e-12 * l1.g_norm * l2.g_norm)) continue;  // parallel
      const double b1 = l1.b;
      const double b2 = l2.b;
      cand.Add(V2((b1 * g2.y() - g1.y() * b2) / det, (g1.x() * b2 - g2.x() * b1) / det));
    }
  }
  return cand;
}

/// The feasible set of x = f_M,1 [Donner2018 eq. 19–20], f_M,2 = f_o − x [eq. 18]: the two
/// disks and the two torque strips, with the tolerance of `force_scale`.
FeasibleSet MakeFeasibleSet(const Beam2dInput& in, const V2& f_o, double force_scale) {
  const V2& r1 = in.r[0];
  const V2& r2 = in.r[1];
  const V2& f1 = in.f[0];
  const V2& f2 = in.f[1];
  const double tf1 = Cross(r1, f1);  // [Donner2018 eq. 3]
  const double tf2 = Cross(r2, f2);
  FeasibleSet fs;
  fs.tol = kRelTol * force_scale + std::numeric_limits<double>::min();
  fs.disk[0] = {0.5 * f1, 0.5 * f1.norm()};
  fs.disk[1] = {f_o - 0.5 * f2, 0.5 * f2.norm()};
  const double lever_scale = r1.norm() + r2.norm();
  fs.strip[0] = {Perp(r1), std::min(0.0, tf1), std::max(0.0, tf1), r1.norm() > 1e-14 * lever_scale};
  // r_2 × (f_o − x) ∈ [min(0, t_f,2), max(0, t_f,2)]  ⇔  r_2 × x ∈ r_2 × f_o − [·].
  const double r2_fo = Cross(r2, f_o);
  fs.strip[1] = {Perp(r2), r2_fo - std::max(0.0, tf2), r2_fo - std::min(0.0, tf2),
                 r2.norm() > 1e-14 * lever_scale};
  for (Strip& s : fs.strip) s.slack = fs.tol * s.g.norm();
  return fs;
}

/// Stage 1: the range [T_lo, T_hi] of T_f(x) = c · x + r_2 × f_o over F (c = perp(r_1 − r_2)),
/// from the feasible candidates; x = f_1 when round-off leaves none.
std::pair<double, double> ForceTorqueRange(const FeasibleSet& fs, const V2& c, const V2& f1,
                                           double r2_fo) {
  double best_hi = -std::numeric_limits<double>::infinity();
  double best_lo = std::numeric_limits<double>::infinity();
  const Candidates cand = EnumerateCandidates(fs, c);
  for (int k = 0; k < cand.size; ++k) {
    const V2& x = cand.x[static_cast<size_t>(k)];
    const double v = c.dot(x);
    // A value inside the range found so far changes neither end: its feasibility is not
    // tested (same range as testing every candidate).
    if (v >= best_lo && v <= best_hi) continue;
    if (!fs.Contains(x)) continue;
    best_hi = std::max(best_hi, v);
    best_lo = std::min(best_lo, v);
  }
  if (!(best_hi >= best_lo)) {  // round-off only: x = f_1 is always feasible
    best_hi = best_lo = c.dot(f1);
  }
  return {best_lo + r2_fo, best_hi + r2_fo};
}

/// Torque split [Donner2018 eq. 21] of the remainder R = t_M,1 + t_M,2 [eq. 18]: both of the
/// sign of R, in proportion to the applied torques of that sign (P, N their sums).
void SplitTorques(const Beam2dInput& in, double rem, double pos, double neg, double t_tol,
                  Beam2dOutput* out) {
  const double t1 = in.t[0];
  const double t2 = in.t[1];
  Beam2dCases& cases = out->cases;
  if (std::abs(rem) <= t_tol) {
    cases.torque = Beam2dTorqueCase::kThroughForces;
  }
  if (rem > 0.0) {
    const double share = std::min(1.0, rem / pos);
    out->t_M[0] = share * std::max(t1, 0.0);
    out->t_M[1] = share * std::max(t2, 0.0);
    if (std::abs(rem) > t_tol) {
      cases.torque = (t1 > t_tol && t2 > t_tol && rem < pos - t_tol)
                         ? Beam2dTorqueCase::kSharedTorques
                         : Beam2dTorqueCase::kAppliedTorques;
    }
  } else if (rem < 0.0) {
    const double share = std::min(1.0, rem / neg);
    out->t_M[0] = share * std::min(t1, 0.0);
    out->t_M[1] = share * std::min(t2, 0.0);
    if (std::abs(rem) > t_tol) {
      cases.torque = (t1 < -t_tol && t2 < -t_tol && rem > neg + t_tol)
                         ? Beam2dTorqueCase::kSharedTorques
                         : Beam2dTorqueCase::kAppliedTorques;
    }
  }
}

/// Donner2018's labels (classification only): no internal torque, and eq. 24's case.
void SetDonnerLabels(const Beam2dInput& in, double tf1, double tf2, Beam2dCases* cases) {
  const double t1 = in.t[0];
  const double t2 = in.t[1];
  const double s_f1 = Sign(tf1);
  const double s_f2 = Sign(tf2);
  cases->donner_no_torque_internal =
      s_f1 != 0.0 && s_f1 == s_f2 && Sign(t1) == s_f1 && Sign(t2) == s_f1;
  const double tfi_max = s_f1 * std::min(std::abs(tf1), std::abs(tf2));
  for (int k = 0; k < 2; ++k) {
    const double t_k = in.t[k];
    const double t_j = in.t[1 - k];
    if (s_f1 != 0.0 && s_f1 == s_f2 && Sign(t_k) == s_f1 && Sign(t_j) == -s_f1 &&
        std::abs(2.0 * tfi_max + t_k) > std::abs(t_j)) {
      cases->donner_eq24 = true;  // [Donner2018 eq. 24]
    }
  }
}

/// Stage 2: minimise ‖x‖ + ‖f_o − x‖ on L ∩ F, L = {x : c·x = T_f* − r_2 × f_o}, d = r_1 − r_2,
/// c = perp(d): the segment of L inside F, then the reflection principle for the foci 0 and f_o.
void MinimiseForces(const FeasibleSet& fs, const V2& d, const V2& c, const V2& f_o, double t_f_star,
                    double r2_fo, Beam2dOutput* out) {
  Beam2dCases& cases = out->cases;
  const double d_norm = d.norm();
  const V2 u = d / d_norm;
  const V2 n_hat = c / d_norm;
  const double ell = (t_f_star - r2_fo) / d_norm;  // n̂·x = ℓ on L
  const V2 p0 = ell * n_hat;
  double s_lo = -std::numeric_limits<double>::infinity();
  double s_hi = std::numeric_limits<double>::infinity();
  for (const Disk& disk : fs.disk) {
    const V2 w = p0 - disk.c;
    const double b = u.dot(w);
    const double disc = std::max(b * b - (w.squaredNorm() - disk.rho * disk.rho), 0.0);
    const double root = std::sqrt(disc);
    s_lo = std::max(s_lo, -b - root);
    s_hi = std::min(s_hi, -b + root);
  }
  for (const Strip& s : fs.strip) {
    if (!s.active) continue;
    const double gu = s.g.dot(u);
    if (!(std::abs(gu) > 1e-12 * s.g.norm())) continue;  // strip parallel to L
    const double gp = s.g.dot(p0);
    const double a = (s.lo - gp) / gu;
    const double b = (s.hi - gp) / gu;
    s_lo = std::max(s_lo, std::min(a, b));
    s_hi = std::min(s_hi, std::max(a, b));
  }
  if (s_lo > s_hi) s_lo = s_hi = 0.5 * (s_lo + s_hi);
  // Foci 0 and f_o: distances a_0, a_1 from L, along-line coordinates 0 and u·f_o.
  const double a0 = std::abs(ell);
  const double a1 = std::abs(n_hat.dot(f_o) - ell);
  const double s1 = u.dot(f_o);
  double s_star = 0.0;
  double s;
  if (a0 + a1 > fs.tol) {
    s_star = s1 * a0 / (a0 + a1);  // reflection principle
    s = std::clamp(s_star, s_lo, s_hi);
  } else {  // both foci on L: minimisers [min(0, s1), max(0, s1)] ∩ [s_lo, s_hi]
    cases.force_tie = true;
    const double m_lo = std::max(std::min(0.0, s1), s_lo);
    const double m_hi = std::min(std::max(0.0, s1), s_hi);
    s_star = m_lo <= m_hi ? 0.5 * (m_lo + m_hi) : std::clamp(0.5 * s1, s_lo, s_hi);
    s = s_star;
  }
  if (s_star < s_lo - fs.tol || s_star > s_hi + fs.tol) {
    cases.force = Beam2dForceCase::kBoundary;
  } else if ((-ell) * (n_hat.dot(f_o) - ell) <= 0.0) {
    cases.force = Beam2dForceCase::kAlongResultant;
  } else {
    cases.force = Beam2dForceCase::kReflected;
  }
  const V2 x = p0 + s * u;
  out->f_M[0] = x;
  out->f_M[1] = f_o - x;
}

}  // namespace

Beam2dOutput SolveBeam2d(const Beam2dInput& in) {
  Beam2dOutput out;
  const V2& r1 = in.r[0];
  const V2& r2 = in.r[1];
  const V2& f1 = in.f[0];
  const V2& f2 = in.f[1];
  const double t1 = in.t[0];
  const double t2 = in.t[1];
  const V2 f_o = f1 + f2;
  const double tf1 = Cross(r1, f1);  // [Donner2018 eq. 3]
  const double tf2 = Cross(r2, f2);
  const double t_o = tf1 + tf2 + t1 + t2;
  const double force_scale = f1.norm() + f2.norm();
  const double torque_scale = std::abs(tf1) + std::abs(tf2) + std::abs(t1) + std::abs(t2);
  const FeasibleSet fs = MakeFeasibleSet(in, f_o, force_scale);
  const double r2_fo = Cross(r2, f_o);

  // Stage 1: T_f* = t_o clamped to what F and the applied torques' signs allow.
  const V2 d = r1 - r2;
  const V2 c = Perp(d);
  const auto [t_lo, t_hi] = ForceTorqueRange(fs, c, f1, r2_fo);
  const double pos = std::max(t1, 0.0) + std::max(t2, 0.0);  // P
  const double neg = std::min(t1, 0.0) + std::min(t2, 0.0);  // N
  double lo = std::max(t_lo, t_o - pos);
  double hi = std::min(t_hi, t_o - neg);
  if (lo > hi) lo = hi = 0.5 * (lo + hi);
  const double t_f_star = std::clamp(t_o, lo, hi);
  const double rem = t_o - t_f_star;  // R = t_M,1 + t_M,2 [Donner2018 eq. 18]

  // Torque split [Donner2018 eq. 21]: both of the sign of R; equal θ when not unique.
  SplitTorques(in, rem, pos, neg, kRelTol * torque_scale, &out);
  SetDonnerLabels(in, tf1, tf2, &out.cases);
  MinimiseForces(fs, d, c, f_o, t_f_star, r2_fo, &out);
  return out;
}

MethodInfo Beam2dMethod::StaticInfo() {
  MethodInfo info;
  info.capabilities.cost = "O(1): a closed form for n = 2";
  info.id = "beam2d";
  info.display_name = "Analytic planar two-effector decomposition (pTtTC)";
  info.citation = "Donner2018 Sec. III-C, eq. 17-21 and 24, Fig. 7(c)";
  info.summary =
      "closed-form s = 0, w -> 1 solution of eq. 17-21 for n = 2 in the x/y-plane (torque about "
      "z): torque through torque compensation first, then minimum manipulation force";
  info.capabilities.min_effectors = 2;
  info.capabilities.max_effectors = 2;
  info.capabilities.rotation_invariant = false;
  info.invariance_note =
      "applies only to problems in the x/y-plane of {o} (rotations about z keep the answer "
      "consistent, others make it not applicable); when both applied torques share the sign of "
      "the remaining torque the optimum of eq. 17-21 is a segment and the equal-theta split "
      "(eq. 23) is returned";
  return info;
}

void Beam2dMethod::DoDecompose(const Problem& p, Decomposition* out) {
  const double lever = std::max(p.r.col(0).norm(), p.r.col(1).norm());
  const double force = std::max(p.h.col(0).head<3>().norm(), p.h.col(1).head<3>().norm());
  const double torque =
      std::max(p.h.col(0).tail<3>().norm(), p.h.col(1).tail<3>().norm()) + lever * force;
  const bool keep_out_of_plane = params_.out_of_plane == "keep";
  bool planar = true;
  for (Eigen::Index i = 0; i < 2; ++i) {
    planar = planar && std::abs(p.r(2, i)) <= kPlanarTol * lever;
    if (keep_out_of_plane) continue;
    planar = planar && std::abs(p.h(2, i)) <= kPlanarTol * force &&
             std::abs(p.h(3, i)) <= kPlanarTol * torque &&
             std::abs(p.h(4, i)) <= kPlanarTol * torque;
  }
  if (!planar) {
    out->message.assign(
        keep_out_of_plane
            ? "beam2d needs the effectors in the x/y-plane (r_z = 0)"
            : "beam2d needs a planar problem: r_z = 0, f_z = 0 and t_x = t_y = 0 for both "
              "effectors (out_of_plane=keep projects recordings into the plane)");
    out->status = Status::kNotApplicable;
    return;
  }
  if (!((p.r.col(0) - p.r.col(1)).norm() > 1e-12 * lever)) {
    out->message.assign("beam2d needs two distinct effector positions");
    out->status = Status::kNotApplicable;
    return;
  }
  Beam2dInput in;
  for (int i = 0; i < 2; ++i) {
    in.r[i] = p.r.col(i).head<2>();
    in.f[i] = p.h.col(i).head<2>();
    in.t[i] = p.h(5, i);
  }
  const Beam2dOutput sol = SolveBeam2d(in);
  out->h_M.setZero();
  for (int i = 0; i < 2; ++i) {
    out->h_M.col(i).head<2>() = sol.f_M[i];
    out->h_M(5, i) = sol.t_M[i];
    if (keep_out_of_plane) {
      // Deviation (Donner2018 Sec. VI projects into the plane): f_z, t_x, t_y unanalysed.
      out->h_M(2, i) = p.h(2, i);
      out->h_M(3, i) = p.h(3, i);
      out->h_M(4, i) = p.h(4, i);
    }
  }
  last_cases_ = sol.cases;
}

}  // namespace wb
