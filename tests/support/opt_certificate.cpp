#include "tests/support/opt_certificate.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace wb::testing {
namespace {

// S(r) y = r × y, written out so that nothing of the framework's grasp code is reused.
Matrix3d Cross(const Vector3d& r) {
  Matrix3d m;
  m << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  return m;
}

// A component of h_M below a share of σ counts as zero: its direction is noise (an interior-point
// iterate or Ipopt's smoothed norms leave ~1e-9 σ where the optimum has 0), so its stationarity
// condition is the subgradient one (‖p‖ ≤ α), met by the vanishing-component fix below. Which
// share is right depends on the solver, so each of these is tried (the bound is valid for all).
constexpr double kVanishingThresholds[] = {1e-12, 1e-9, 1e-7, 1e-5};
// A ball whose slack is below this share of σ may carry a multiplier. Including an inactive
// ball only adds an unknown that the least squares sets to ~0, so the threshold is generous.
constexpr double kActive = 1e-6;
// A ball (20) whose radius ‖r_i × f_i‖/2 is below this share of σ is treated as the equality
// S(r_i) f_M,i = 0 with a free multiplier vector (its constant term costs ≤ 2 ‖μ‖ ρ, negligible).
constexpr double kPointBall = 1e-12;

// One ball ‖M x − c‖ ≤ ρ of an effector and its multiplier μ.
struct Ball {
  Vector3d c = Vector3d::Zero();
  double rho = 0.0;
  enum Kind { kNone, kNormal, kFree } kind = kNone;  // μ = 0, μ = ν n, μ free
  Vector3d n = Vector3d::Zero();                     // outward unit normal (kNormal)
  int column = -1;                                   // first unknown in the least squares
  Vector3d mu = Vector3d::Zero();
};

struct Effector {
  Vector3d r, f, t, f_m, t_m;
  Matrix3d s_r;       // S(r)
  Ball b1, b2, b3;    // (19) on f_M, (20) on S(r) f_M, (21) on t_M
  bool f_eq = false;  // stationarity equation of the force part is used
  bool t_eq = false;
  bool f_vanishes = false, t_vanishes = false;
  int xi_column = -1;  // s = 1: ξ unknown (else fixed or absent)
  Vector3d xi = Vector3d::Zero();
};

Vector3d Unit(const Vector3d& v) { return v / v.norm(); }

/// min ‖A x − b‖ over x with x_k ≥ 0 where `nonnegative(k)`, the other entries free: the free
/// columns are projected out, Lawson–Hanson's active-set NNLS (Solving Least Squares Problems,
/// 1974, ch. 23) solves for the others, and the free entries follow by least squares.
Eigen::VectorXd MixedNnls(const Eigen::MatrixXd& a, const Eigen::VectorXd& b,
                          const std::vector<bool>& nonnegative) {
  const int columns = static_cast<int>(a.cols());
  std::vector<int> free_cols, nn_cols;
  for (int k = 0; k < columns; ++k) (nonnegative[k] ? nn_cols : free_cols).push_back(k);
  Eigen::MatrixXd a_free(a.rows(), static_cast<Eigen::Index>(free_cols.size()));
  Eigen::MatrixXd a_nn(a.rows(), static_cast<Eigen::Index>(nn_cols.size()));
  for (size_t k = 0; k < free_cols.size(); ++k) a_free.col(k) = a.col(free_cols[k]);
  for (size_t k = 0; k < nn_cols.size(); ++k) a_nn.col(k) = a.col(nn_cols[k]);
  const auto cod = a_free.completeOrthogonalDecomposition();
  const auto project = [&](const Eigen::MatrixXd& m) -> Eigen::MatrixXd {
    // Rank 0 or nothing to project: the projection is the identity (and Eigen's solve would
    // bind references into empty blocks).
    if (free_cols.empty() || m.cols() == 0 || cod.rank() == 0) return m;
    return Eigen::MatrixXd(m - a_free * cod.solve(m));
  };
  const Eigen::MatrixXd e = project(a_nn);
  const Eigen::VectorXd f = project(b);
  const int m = static_cast<int>(nn_cols.size());
  Eigen::VectorXd x = Eigen::VectorXd::Zero(m);
  std::vector<bool> passive(static_cast<size_t>(m), false);
  const auto solve_passive = [&]() {
    std::vector<int> idx;
    for (int k = 0; k < m; ++k) {
      if (passive[static_cast<size_t>(k)]) idx.push_back(k);
    }
    Eigen::MatrixXd ep(e.rows(), static_cast<Eigen::Index>(idx.size()));
    for (size_t k = 0; k < idx.size(); ++k) ep.col(k) = e.col(idx[k]);
    const Eigen::VectorXd zp = ep.completeOrthogonalDecomposition().solve(f);
    Eigen::VectorXd z = Eigen::VectorXd::Zero(m);
    for (size_t k = 0; k < idx.size(); ++k) z(idx[k]) = zp(static_cast<Eigen::Index>(k));
    return z;
  };
  const double tol = 1e-14 * std::max(1.0, f.norm());
  for (int outer = 0; outer < 3 * m + 3; ++outer) {
    const Eigen::VectorXd grad = e.transpose() * (f - e * x);
    int t = -1;
    for (int k = 0; k < m; ++k) {
      if (!passive[static_cast<size_t>(k)] && grad(k) > tol && (t < 0 || grad(k) > grad(t))) {
        t = k;
      }
    }
    if (t < 0) break;
    passive[static_cast<size_t>(t)] = true;
    for (int inner = 0; inner < 3 * m + 3; ++inner) {
      const Eigen::VectorXd z = solve_passive();
      double alpha = 1.0;
      bool feasible = true;
      for (int k = 0; k < m; ++k) {
        if (passive[static_cast<size_t>(k)] && z(k) <= 0.0) {
          feasible = false;
          alpha = std::min(alpha, x(k) / (x(k) - z(k)));
        }
      }
      if (feasible) {
        x = z;
        break;
      }
      x += alpha * (z - x);
      for (int k = 0; k < m; ++k) {
        if (passive[static_cast<size_t>(k)] && x(k) <= 1e-300) {
          passive[static_cast<size_t>(k)] = false;
          x(k) = 0.0;
        }
      }
    }
  }
  Eigen::VectorXd out = Eigen::VectorXd::Zero(columns);
  for (int k = 0; k < m; ++k) out(nn_cols[static_cast<size_t>(k)]) = x(k);
  if (!free_cols.empty()) {
    const Eigen::VectorXd x_free = cod.solve(Eigen::VectorXd(b - a_nn * x));
    for (size_t k = 0; k < free_cols.size(); ++k) out(free_cols[k]) = x_free(k);
  }
  return out;
}

}  // namespace

OptRecheck RecheckOptAnswer(const Problem& p, const Wrenches& h_M, int s, double w) {
  const Eigen::Index n = p.n();
  OptRecheck out;
  double sigma = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Vector3d f = p.h.col(i).head<3>();
    sigma = std::max({sigma, f.norm(), p.h.col(i).tail<3>().norm(), p.r.col(i).cross(f).norm()});
  }

  // (18), each row relative to the magnitudes it sums.
  Vector3d force_sum = Vector3d::Zero(), torque_sum = Vector3d::Zero();
  Vector3d force_obj = Vector3d::Zero(), torque_obj = Vector3d::Zero();
  double force_scale = 0.0, torque_scale = 0.0;
  std::vector<Effector> eff(static_cast<size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    Effector& e = eff[static_cast<size_t>(i)];
    e.r = p.r.col(i);
    e.f = p.h.col(i).head<3>();
    e.t = p.h.col(i).tail<3>();
    e.f_m = h_M.col(i).head<3>();
    e.t_m = h_M.col(i).tail<3>();
    e.s_r = Cross(e.r);
    force_sum += e.f_m;
    force_obj += e.f;
    torque_sum += e.r.cross(e.f_m) + e.t_m;
    torque_obj += e.r.cross(e.f) + e.t;
    force_scale += e.f.norm() + e.f_m.norm();
    torque_scale += e.r.norm() * (e.f.norm() + e.f_m.norm()) + e.t.norm() + e.t_m.norm();
  }
  const auto rel = [](double residual, double scale) {
    return scale > 0.0 ? residual / scale : residual;  // an all-zero problem: exact zero
  };
  out.equality = std::max(rel((force_sum - force_obj).cwiseAbs().maxCoeff(), force_scale),
                          rel((torque_sum - torque_obj).cwiseAbs().maxCoeff(), torque_scale));

  // (19)–(21) as distances outside the balls, and the cost of eq. 17.
  double ball = 0.0;
  for (Effector& e : eff) {
    const Vector3d rf = e.r.cross(e.f);
    e.b1.c = 0.5 * e.f;
    e.b1.rho = 0.5 * e.f.norm();
    e.b2.c = 0.5 * rf;
    e.b2.rho = 0.5 * rf.norm();
    e.b3.c = 0.5 * e.t;
    e.b3.rho = 0.5 * e.t.norm();
    ball = std::max(ball, (e.f_m - e.b1.c).norm() - e.b1.rho);
    ball = std::max(ball, (e.r.cross(e.f_m) - e.b2.c).norm() - e.b2.rho);
    ball = std::max(ball, (e.t_m - e.b3.c).norm() - e.b3.rho);
    out.cost += (1.0 - w) * e.f_m.norm() + s * w * e.r.cross(e.f_m).norm() + w * e.t_m.norm();
  }
  out.ball = sigma > 0.0 ? std::max(ball, 0.0) / sigma : std::max(ball, 0.0);
  if (!(sigma > 0.0)) {
    // h = 0: the feasible set is h_M = 0 and J* = 0.
    out.lower_bound = 0.0;
    out.gap = out.cost;
    return out;
  }

  // Every choice of multipliers gives a valid bound; the reconstruction depends on which
  // components of h_M count as zero, so it is tried with several thresholds and the largest
  // bound kept.
  double best_bound = -std::numeric_limits<double>::infinity();
  for (const double vanishing : kVanishingThresholds) {
    std::vector<Effector> eff_try = eff;
    // Unknowns of the least squares: λ_F, λ_T, then per effector the multipliers of the balls
    // that may be active and, for s = 1, ξ where S(r_i) f_M,i vanishes.
    int columns = 6;
    for (Effector& e : eff_try) {
      const double fm = e.f_m.norm(), tm = e.t_m.norm();
      const bool has_f = e.f.norm() > 0.0, has_t = e.t.norm() > 0.0;
      e.f_vanishes = has_f && fm <= vanishing * sigma;
      e.t_vanishes = has_t && tm <= vanishing * sigma;
      e.f_eq = has_f && !e.f_vanishes;
      e.t_eq = has_t && !e.t_vanishes;
      const bool has_r = e.r.norm() > 0.0;
      if (e.f_eq) {
        if (e.b1.rho - (e.f_m - e.b1.c).norm() <= kActive * sigma) {
          e.b1.kind = Ball::kNormal;
          e.b1.n = Unit(e.f_m - e.b1.c);
          e.b1.column = columns++;
        }
        if (has_r) {
          const Vector3d d2 = e.r.cross(e.f_m) - e.b2.c;
          if (e.b2.rho <= kPointBall * sigma) {
            e.b2.kind = Ball::kFree;
            e.b2.column = columns;
            columns += 3;
          } else if (e.b2.rho - d2.norm() <= kActive * sigma) {
            e.b2.kind = Ball::kNormal;
            e.b2.n = Unit(d2);
            e.b2.column = columns++;
          }
        }
        if (s == 1 && w > 0.0 && has_r && e.b2.kind != Ball::kFree) {
          const Vector3d rfm = e.r.cross(e.f_m);
          if (rfm.norm() > vanishing * sigma) {
            e.xi = Unit(rfm);
          } else {
            // S(r_i) f_M,i = 0: ξ is any subgradient, ‖ξ‖ ≤ 1, and the ball (20) is active at 0
            // with a multiple ν₂ ≥ 0 of its normal. Both multiply S(r_i)ᵀ, so the least squares
            // solves for their sum m = s w ξ + ν₂ n₂, split afterwards.
            if (e.b2.kind == Ball::kNormal) {
              columns = e.b2.column;  // the ν₂ column is the first of m's
              e.b2.column = -1;
            }
            e.xi_column = columns;
            columns += 3;
          }
        }
      }
      if (e.t_eq && e.b3.rho - (e.t_m - e.b3.c).norm() <= kActive * sigma) {
        e.b3.kind = Ball::kNormal;
        e.b3.n = Unit(e.t_m - e.b3.c);
        e.b3.column = columns++;
      }
    }
    int rows = 0;
    for (const Effector& e : eff_try) rows += 3 * (e.f_eq + e.t_eq);

    // Stationarity of L at h_M: force part −λ_F + S(r) λ_T + μ_1 + S(r)ᵀ μ_2 + s w S(r)ᵀ ξ
    // = −(1 − w) f̂_M, torque part −λ_T + μ_3 = −w t̂_M.
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(rows, columns);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(rows);
    int row = 0;
    for (const Effector& e : eff_try) {
      if (e.f_eq) {
        a.block<3, 3>(row, 0) = -Matrix3d::Identity();
        a.block<3, 3>(row, 3) = e.s_r;
        if (e.b1.kind == Ball::kNormal) a.block<3, 1>(row, e.b1.column) = e.b1.n;
        if (e.b2.kind == Ball::kNormal && e.b2.column >= 0) {
          a.block<3, 1>(row, e.b2.column) = e.s_r.transpose() * e.b2.n;
        } else if (e.b2.kind == Ball::kFree) {
          a.block<3, 3>(row, e.b2.column) = e.s_r.transpose();
        }
        b.segment<3>(row) = -(1.0 - w) * Unit(e.f_m);
        if (e.xi_column >= 0) {
          a.block<3, 3>(row, e.xi_column) = e.s_r.transpose();  // m = s w ξ (+ ν₂ n₂)
        } else {
          b.segment<3>(row) -= s * w * e.s_r.transpose() * e.xi;
        }
        // Rows weighted by ‖f_M,i‖: the error of the direction f̂_M,i is the iterate's error
        // divided by ‖f_M,i‖, so the larger components are the more accurate equations.
        const double weight = e.f_m.norm() / sigma;
        a.middleRows<3>(row) *= weight;
        b.segment<3>(row) *= weight;
        row += 3;
      }
      if (e.t_eq) {
        a.block<3, 3>(row, 3) = -Matrix3d::Identity();
        if (e.b3.kind == Ball::kNormal) a.block<3, 1>(row, e.b3.column) = e.b3.n;
        b.segment<3>(row) = -w * Unit(e.t_m);
        const double weight = e.t_m.norm() / sigma;
        a.middleRows<3>(row) *= weight;
        b.segment<3>(row) *= weight;
        row += 3;
      }
    }
    // Columns scaled to unit norm, so that the rank decision does not depend on units.
    Eigen::VectorXd column_scale = Eigen::VectorXd::Ones(columns);
    for (int k = 0; k < columns; ++k) {
      const double norm = a.col(k).norm();
      if (norm > 0.0) column_scale(k) = 1.0 / norm;
    }
    // The multipliers ν of the balls' normals must be ≥ 0 for the bound to be tight (a negative
    // one costs 2 |ν| ρ); λ, ξ and the free μ are free.
    std::vector<bool> nonnegative(static_cast<size_t>(columns), false);
    for (const Effector& e : eff_try) {
      for (const Ball* bl : {&e.b1, &e.b2, &e.b3}) {
        if (bl->kind == Ball::kNormal && bl->column >= 0) {
          nonnegative[static_cast<size_t>(bl->column)] = true;
        }
      }
    }
    Eigen::VectorXd x = Eigen::VectorXd::Zero(columns);
    if (rows > 0) {
      const Eigen::MatrixXd scaled = a * column_scale.asDiagonal();
      x = column_scale.asDiagonal() * MixedNnls(scaled, b, nonnegative);
    }
    const Vector3d lambda_f = x.segment<3>(0), lambda_t = x.segment<3>(3);
    for (Effector& e : eff_try) {
      for (Ball* bl : {&e.b1, &e.b2, &e.b3}) {
        if (bl->kind == Ball::kNormal && bl->column >= 0) bl->mu = x(bl->column) * bl->n;
        if (bl->kind == Ball::kFree) bl->mu = x.segment<3>(bl->column);
      }
      if (e.xi_column >= 0) {
        const Vector3d m = x.segment<3>(e.xi_column);
        if (e.b2.kind == Ball::kNormal) {
          const double nu2 = std::max(0.0, m.dot(e.b2.n));
          e.b2.mu = nu2 * e.b2.n;
          e.xi = (m - e.b2.mu) / (s * w);
        } else {
          e.xi = m / (s * w);
        }
      }
      if (e.xi.norm() > 1.0) e.xi.normalize();  // ‖ξ‖ ≤ 1 keeps w‖S f‖ ≥ w ξᵀ S f
    }

    // Vanishing components: the balls (19), (20) or (21) are active at 0 with outward normal
    // −x̂_i; their multipliers ν ≥ 0 (and ξ) are chosen to bring ‖p‖ under its weight, which is
    // what the subgradient condition at 0 asks. Projected coordinate descent on ‖p‖².
    for (Effector& e : eff_try) {
      const bool has_r = e.r.norm() > 0.0;
      if (e.f_vanishes) {
        const Vector3d p0 = -lambda_f + e.s_r * lambda_t;
        const Vector3d n1 = -Unit(e.f);
        const Vector3d rf = e.r.cross(e.f);
        const bool b2_point = rf.norm() <= 2.0 * kPointBall * sigma;
        const Vector3d v2 =
            has_r && !b2_point ? Vector3d(e.s_r.transpose() * -Unit(rf)) : Vector3d::Zero();
        double nu1 = 0.0, nu2 = 0.0;
        Vector3d m2 = Vector3d::Zero();  // free μ_2 of a point ball (20)
        Vector3d xi = Vector3d::Zero();
        const double r2 = e.r.squaredNorm();
        for (int sweep = 0; sweep < 50; ++sweep) {
          const auto total = [&] {
            return Vector3d(p0 + nu1 * n1 + nu2 * v2 + e.s_r.transpose() * (m2 + s * w * xi));
          };
          nu1 = std::max(0.0, -(total() - nu1 * n1).dot(n1));
          if (v2.squaredNorm() > 0.0) {
            nu2 = std::max(0.0, -(total() - nu2 * v2).dot(v2) / v2.squaredNorm());
          }
          if (has_r && r2 > 0.0) {
            // y × r = −q⊥ (the part of q normal to r) is solved by y = −(r × q) / ‖r‖².
            if (b2_point) {
              const Vector3d q = total() - e.s_r.transpose() * m2;
              m2 = -e.r.cross(q) / r2;
            } else if (s == 1 && w > 0.0) {
              const Vector3d q = total() - s * w * (e.s_r.transpose() * xi);
              xi = -e.r.cross(q) / (s * w * r2);
              if (xi.norm() > 1.0) xi.normalize();
            }
          }
        }
        e.b1.kind = Ball::kNormal;
        e.b1.mu = nu1 * n1;
        if (b2_point && has_r) {
          e.b2.kind = Ball::kFree;
          e.b2.mu = m2;
        } else if (v2.squaredNorm() > 0.0) {
          e.b2.kind = Ball::kNormal;
          e.b2.mu = nu2 * -Unit(rf);
        }
        e.xi = xi;
      }
      if (e.t_vanishes) {
        const Vector3d n3 = -Unit(e.t);
        e.b3.kind = Ball::kNormal;
        e.b3.mu = std::max(0.0, lambda_t.dot(n3)) * n3;
      }
    }

    // The bound: constant part plus the per-effector minima over ‖f_M‖ ≤ ‖f‖, ‖t_M‖ ≤ ‖t‖.
    double bound = lambda_f.dot(force_obj) + lambda_t.dot(torque_obj);
    for (const Effector& e : eff_try) {
      for (const Ball* bl : {&e.b1, &e.b2, &e.b3}) {
        if (bl->kind != Ball::kNone) bound -= bl->mu.dot(bl->c) + bl->mu.norm() * bl->rho;
      }
      const Vector3d p_f = -lambda_f + e.s_r * lambda_t + e.b1.mu + e.s_r.transpose() * e.b2.mu +
                           s * w * (e.s_r.transpose() * e.xi);
      const Vector3d q_t = -lambda_t + e.b3.mu;
      bound += e.f.norm() * std::min(0.0, (1.0 - w) - p_f.norm());
      bound += e.t.norm() * std::min(0.0, w - q_t.norm());
    }
    best_bound = std::max(best_bound, bound);
  }
  const double bound = best_bound;
  out.lower_bound = bound;
  out.gap = (out.cost - bound) / std::max(out.cost, sigma);
  return out;
}

::testing::AssertionResult PassesOptRecheck(const Problem& p, const Decomposition& d, int s,
                                            double w, double tol) {
  if (d.status != Status::kOk) {
    return ::testing::AssertionFailure() << "status " << StatusName(d.status) << ": " << d.message;
  }
  if (!d.h_M.allFinite() || !d.h_I.allFinite()) {
    return ::testing::AssertionFailure() << "non-finite h_M or h_I";
  }
  const double split = (d.h_M + d.h_I - p.h).cwiseAbs().maxCoeff();
  const double magnitude = std::max(p.h.cwiseAbs().maxCoeff(), d.h_M.cwiseAbs().maxCoeff());
  // h_I = h − h_M is one subtraction per entry: a few ulps of the larger operand.
  if (!(split <= 8.0 * 2.2e-16 * magnitude)) {
    return ::testing::AssertionFailure() << "h_M + h_I - h = " << split;
  }
  const OptRecheck c = RecheckOptAnswer(p, d.h_M, s, w);
  if (!(c.equality <= tol) || !(c.ball <= tol) || !(std::abs(c.gap) <= tol)) {
    return ::testing::AssertionFailure()
           << "re-check: G h_M - G h " << c.equality << ", outside (19)-(21) by " << c.ball
           << " sigma, J(h_M) " << c.cost << " vs lower bound " << c.lower_bound << " (gap "
           << c.gap << ") > " << tol;
  }
  return ::testing::AssertionSuccess();
}

}  // namespace wb::testing
