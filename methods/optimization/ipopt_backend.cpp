#include "methods/optimization/ipopt_backend.hpp"

#include <IpIpoptApplication.hpp>
#include <IpIpoptCalculatedQuantities.hpp>
#include <IpIpoptData.hpp>
#include <IpTNLP.hpp>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <vector>

#include "framework/core/skew.hpp"
#include "methods/ipopt_lock.hpp"

namespace wb {
namespace {

// Same notion of "exactly zero" as the ipm backend (see socp_ipm.cpp): below 1e-13 of the
// wrench scale a ball is a point and becomes an equality.
constexpr double kZeroNorm = 1e-13;
constexpr double kRankTolerance = 1e-12;

using Ipopt::Index;
using Ipopt::Number;

// One effector of the NLP: f_M = B_f z (k_f ∈ {0, 1, 3} variables), t_M (k_t ∈ {0, 3}).
struct Effector {
  Eigen::Matrix3d basis_f = Eigen::Matrix3d::Zero();  // first k_f columns used
  int k_f = 0;
  int k_t = 0;
  int offset = 0;  // index of the first variable
  Vector3d r = Vector3d::Zero();
  double rn = 0.0;
  Eigen::Matrix3d s_rhat = Eigen::Matrix3d::Zero();  // S(r̂)
  Vector3d a = Vector3d::Zero();     // f_i / σ
  Vector3d bhat = Vector3d::Zero();  // S(r̂) f_i / σ
  Vector3d c = Vector3d::Zero();     // t_i / σ
  bool has_b2 = false;
  // Each ball x_Mᵀx_M − xᵀx_M ≤ 0 is divided by ‖x‖ so that its value is a distance-like
  // quantity [N or N m, scaled]; Ipopt's absolute constraint tolerances then bound the
  // geometric violation of (19)–(21) directly.
  double inv_b1 = 0.0, inv_b2 = 0.0, inv_b3 = 0.0;
  bool has_k2 = false;
  bool has_k3 = false;
  int row_b1 = -1, row_b2 = -1, row_b3 = -1;
};

// Smoothed norm φ(y) = √(‖y‖² + ε²), its gradient and Hessian.
inline double Phi(const Vector3d& y, double eps) { return std::sqrt(y.squaredNorm() + eps * eps); }

class DonnerNlp final : public Ipopt::TNLP {
 public:
  std::vector<Effector> eff;
  Eigen::MatrixXd eq;     // rank × n_var, orthonormal-row equalities
  Eigen::VectorXd eq_rhs;
  int n_var = 0;
  int n_con = 0;
  double w = 0.5;
  int s = 0;
  double eps = 1e-9;
  Eigen::VectorXd x_opt;
  Eigen::VectorXd lambda_opt;  // constraint multipliers at x_opt
  bool warm = false;           // start from x_opt and lambda_opt (the previous stage)
  Ipopt::SolverReturn status = Ipopt::INTERNAL_ERROR;
  int iterations = 0;
  double dual_inf = 0.0;

  Eigen::Matrix<double, 3, Eigen::Dynamic> Bf(const Effector& e) const {
    return e.basis_f.leftCols(e.k_f);
  }
  Vector3d Force(const Effector& e, const Number* x) const {
    Vector3d f = Vector3d::Zero();
    for (int j = 0; j < e.k_f; ++j) f += x[e.offset + j] * e.basis_f.col(j);
    return f;
  }
  Vector3d Torque(const Effector& e, const Number* x) const {
    return e.k_t == 0 ? Vector3d::Zero()
                      : Vector3d(x[e.offset + e.k_f], x[e.offset + e.k_f + 1],
                                 x[e.offset + e.k_f + 2]);
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = n_var;
    m = n_con;
    nnz_jac_g = static_cast<Index>(eq.rows()) * n_var;
    nnz_h_lag = 0;
    for (const Effector& e : eff) {
      if (e.row_b1 >= 0) nnz_jac_g += e.k_f;
      if (e.row_b2 >= 0) nnz_jac_g += e.k_f;
      if (e.row_b3 >= 0) nnz_jac_g += 3;
      nnz_h_lag += e.k_f * (e.k_f + 1) / 2 + e.k_t * (e.k_t + 1) / 2;
    }
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    for (Index j = 0; j < n; ++j) {
      x_l[j] = -1e19;
      x_u[j] = 1e19;
    }
    for (Index k = 0; k < m; ++k) {
      if (k < eq.rows()) {
        g_l[k] = g_u[k] = eq_rhs(k);
      } else {
        g_l[k] = -1e19;
        g_u[k] = 0.0;  // [Donner2018 eq. 19–21]
      }
    }
    return true;
  }

  bool get_starting_point(Index n, bool, Number* x, bool init_z, Number* z_l, Number* z_u,
                          Index m, bool init_lambda, Number* lambda) override {
    if (warm && x_opt.size() == n && lambda_opt.size() == m) {
      std::copy(x_opt.data(), x_opt.data() + n, x);
      if (init_z) {  // no variable bounds: their multipliers are zero
        std::fill(z_l, z_l + n, 0.0);
        std::fill(z_u, z_u + n, 0.0);
      }
      if (init_lambda) std::copy(lambda_opt.data(), lambda_opt.data() + m, lambda);
      return true;
    }
    // Ball centres h/2: strictly inside (19)–(21).
    for (const Effector& e : eff) {
      for (int j = 0; j < e.k_f; ++j) x[e.offset + j] = e.basis_f.col(j).dot(0.5 * e.a);
      for (int j = 0; j < e.k_t; ++j) x[e.offset + e.k_f + j] = 0.5 * e.c(j);
    }
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& obj) override {
    obj = 0.0;
    for (const Effector& e : eff) {
      if (e.k_f > 0) {
        const Vector3d f = Force(e, x);
        obj += (1.0 - w) * Phi(f, eps);  // [Donner2018 eq. 17]
        if (e.has_k2) obj += s * w * e.rn * Phi(e.s_rhat * f, eps);
      }
      if (e.has_k3) obj += w * Phi(Torque(e, x), eps);
    }
    return true;
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    std::fill(grad, grad + n, 0.0);
    for (const Effector& e : eff) {
      if (e.k_f > 0) {
        const Vector3d f = Force(e, x);
        Vector3d gf = (1.0 - w) * f / Phi(f, eps);
        if (e.has_k2) {
          const Vector3d y = e.s_rhat * f;
          gf += s * w * e.rn * e.s_rhat.transpose() * y / Phi(y, eps);
        }
        for (int j = 0; j < e.k_f; ++j) grad[e.offset + j] = e.basis_f.col(j).dot(gf);
      }
      if (e.has_k3) {
        const Vector3d t = Torque(e, x);
        const Vector3d gt = w * t / Phi(t, eps);
        for (int j = 0; j < 3; ++j) grad[e.offset + e.k_f + j] = gt(j);
      }
    }
    return true;
  }

  bool eval_g(Index n, const Number* x, bool, Index, Number* g) override {
    const Eigen::Map<const Eigen::VectorXd> xv(x, n);
    for (Index k = 0; k < eq.rows(); ++k) g[k] = eq.row(k).dot(xv);
    for (const Effector& e : eff) {
      const Vector3d f = Force(e, x);
      if (e.row_b1 >= 0) g[e.row_b1] = e.inv_b1 * (f.squaredNorm() - e.a.dot(f));  // (19)
      if (e.row_b2 >= 0) {
        const Vector3d y = e.s_rhat * f;
        g[e.row_b2] = e.inv_b2 * (y.squaredNorm() - e.bhat.dot(y));  // (20) divided by ‖r_i‖²
      }
      if (e.row_b3 >= 0) {
        const Vector3d t = Torque(e, x);
        g[e.row_b3] = e.inv_b3 * (t.squaredNorm() - e.c.dot(t));  // (21)
      }
    }
    return true;
  }

  bool eval_jac_g(Index n, const Number* x, bool, Index, Index, Index* i_row, Index* j_col,
                  Number* values) override {
    Index p = 0;
    if (values == nullptr) {
      for (Index k = 0; k < eq.rows(); ++k) {
        for (Index j = 0; j < n; ++j) {
          i_row[p] = k;
          j_col[p++] = j;
        }
      }
      for (const Effector& e : eff) {
        for (int row : {e.row_b1, e.row_b2}) {
          if (row < 0) continue;
          for (int j = 0; j < e.k_f; ++j) {
            i_row[p] = row;
            j_col[p++] = e.offset + j;
          }
        }
        if (e.row_b3 >= 0) {
          for (int j = 0; j < 3; ++j) {
            i_row[p] = e.row_b3;
            j_col[p++] = e.offset + e.k_f + j;
          }
        }
      }
      return true;
    }
    for (Index k = 0; k < eq.rows(); ++k) {
      for (Index j = 0; j < n; ++j) values[p++] = eq(k, j);
    }
    for (const Effector& e : eff) {
      const Vector3d f = Force(e, x);
      if (e.row_b1 >= 0) {
        const Vector3d gf = e.inv_b1 * (2.0 * f - e.a);
        for (int j = 0; j < e.k_f; ++j) values[p++] = e.basis_f.col(j).dot(gf);
      }
      if (e.row_b2 >= 0) {
        const Vector3d gf = e.inv_b2 * (e.s_rhat.transpose() * (2.0 * e.s_rhat * f - e.bhat));
        for (int j = 0; j < e.k_f; ++j) values[p++] = e.basis_f.col(j).dot(gf);
      }
      if (e.row_b3 >= 0) {
        const Vector3d gt = e.inv_b3 * (2.0 * Torque(e, x) - e.c);
        for (int j = 0; j < 3; ++j) values[p++] = gt(j);
      }
    }
    return true;
  }

  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool,
              Index, Index* i_row, Index* j_col, Number* values) override {
    Index p = 0;
    if (values == nullptr) {
      for (const Effector& e : eff) {
        for (int a = 0; a < e.k_f; ++a) {
          for (int b = 0; b <= a; ++b) {
            i_row[p] = e.offset + a;
            j_col[p++] = e.offset + b;
          }
        }
        for (int a = 0; a < e.k_t; ++a) {
          for (int b = 0; b <= a; ++b) {
            i_row[p] = e.offset + e.k_f + a;
            j_col[p++] = e.offset + e.k_f + b;
          }
        }
      }
      return true;
    }
    for (const Effector& e : eff) {
      if (e.k_f > 0) {
        const Vector3d f = Force(e, x);
        const double pf = Phi(f, eps);
        // ∇²φ(y) = (I − y yᵀ/φ²)/φ.
        Eigen::Matrix3d hf =
            obj_factor * (1.0 - w) * (Eigen::Matrix3d::Identity() - f * f.transpose() / (pf * pf)) / pf;
        if (e.has_k2) {
          const Vector3d y = e.s_rhat * f;
          const double py = Phi(y, eps);
          hf += obj_factor * s * w * e.rn * e.s_rhat.transpose() *
                ((Eigen::Matrix3d::Identity() - y * y.transpose() / (py * py)) / py) * e.s_rhat;
        }
        if (e.row_b1 >= 0) {
          hf += 2.0 * e.inv_b1 * lambda[e.row_b1] * Eigen::Matrix3d::Identity();
        }
        if (e.row_b2 >= 0) {
          hf += 2.0 * e.inv_b2 * lambda[e.row_b2] * e.s_rhat.transpose() * e.s_rhat;
        }
        const Eigen::MatrixXd hz = Bf(e).transpose() * hf * Bf(e);
        for (int a = 0; a < e.k_f; ++a) {
          for (int b = 0; b <= a; ++b) values[p++] = hz(a, b);
        }
      }
      if (e.k_t > 0) {
        Eigen::Matrix3d ht = Eigen::Matrix3d::Zero();
        if (e.has_k3) {
          const Vector3d t = Torque(e, x);
          const double pt = Phi(t, eps);
          ht += obj_factor * w * (Eigen::Matrix3d::Identity() - t * t.transpose() / (pt * pt)) / pt;
        }
        if (e.row_b3 >= 0) ht += 2.0 * e.inv_b3 * lambda[e.row_b3] * Eigen::Matrix3d::Identity();
        for (int a = 0; a < 3; ++a) {
          for (int b = 0; b <= a; ++b) values[p++] = ht(a, b);
        }
      }
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn st, Index n, const Number* x, const Number*,
                         const Number*, Index m, const Number*, const Number* lambda, Number,
                         const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities* ip_cq) override {
    status = st;
    x_opt = Eigen::Map<const Eigen::VectorXd>(x, n);
    lambda_opt = Eigen::Map<const Eigen::VectorXd>(lambda, m);
    if (ip_data != nullptr) iterations += ip_data->iter_count();
    if (ip_cq != nullptr) dual_inf = ip_cq->curr_dual_infeasibility(Ipopt::NORM_MAX);
  }
};

}  // namespace

struct IpoptBackend::Impl {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
};

IpoptBackend::IpoptBackend() : impl_(std::make_unique<Impl>()) {}
IpoptBackend::~IpoptBackend() {
  const std::lock_guard<std::mutex> lock(IpoptMutex());  // MUMPS frees its state here
  impl_.reset();
}

IpoptBackendResult IpoptBackend::Solve(const Positions& r, const Wrenches& h,
                                       const IpoptBackendSettings& settings, Wrenches* h_M) {
  IpoptBackendResult result;
  const Eigen::Index n = r.cols();
  double sigma = 0.0;  // wrench scale, as in the ipm backend
  for (Eigen::Index i = 0; i < n; ++i) {
    const Vector3d f = h.col(i).head<3>();
    sigma = std::max({sigma, f.norm(), h.col(i).tail<3>().norm(), r.col(i).cross(f).norm()});
  }
  h_M->setZero(6, n);
  if (!(sigma > 0.0)) {
    result.success = true;
    return result;
  }

  Ipopt::SmartPtr<DonnerNlp> nlp = new DonnerNlp();
  nlp->w = settings.w;
  nlp->s = settings.s;
  nlp->eff.resize(static_cast<size_t>(n));
  int offset = 0;
  Vector6d b = Vector6d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    Effector& e = nlp->eff[static_cast<size_t>(i)];
    e.r = r.col(i);
    e.rn = e.r.norm();
    const Vector3d rhat = e.rn > 0.0 ? Vector3d(e.r / e.rn) : Vector3d::Zero();
    e.s_rhat = Skew(rhat);
    e.a = h.col(i).head<3>() / sigma;
    e.c = h.col(i).tail<3>() / sigma;
    e.bhat = rhat.cross(e.a);
    const bool f_fixed = e.a.norm() <= kZeroNorm;
    const bool line = !f_fixed && e.rn > 0.0 && e.bhat.norm() <= kZeroNorm;
    const bool t_fixed = e.c.norm() <= kZeroNorm;
    if (!f_fixed) {
      if (line) {
        e.basis_f.col(0) = rhat;
        e.k_f = 1;
      } else {
        e.basis_f.setIdentity();
        e.k_f = 3;
      }
    }
    e.k_t = t_fixed ? 0 : 3;
    e.has_b2 = !f_fixed && !line && e.rn > 0.0;
    e.has_k2 = settings.s != 0 && settings.w > 0.0 && e.has_b2;
    e.has_k3 = settings.w > 0.0 && !t_fixed;
    e.offset = offset;
    offset += e.k_f + e.k_t;
    const Vector3d a_proj = e.basis_f * (e.basis_f.transpose() * e.a);
    const Vector3d c_proj = t_fixed ? Vector3d::Zero() : e.c;
    b.head<3>() += a_proj;
    b.tail<3>() += e.r.cross(a_proj) + c_proj;
  }
  nlp->n_var = offset;
  // Grasp equalities G h_M = G h [Donner2018 eq. 18] on the free variables, reduced to
  // orthonormal rows by an SVD so that Ipopt sees a full-rank Jacobian.
  Eigen::MatrixXd e_raw = Eigen::MatrixXd::Zero(6, offset);
  for (const Effector& e : nlp->eff) {
    e_raw.block(0, e.offset, 3, e.k_f) = e.basis_f.leftCols(e.k_f);
    e_raw.block(3, e.offset, 3, e.k_f) = Skew(e.r) * e.basis_f.leftCols(e.k_f);
    if (e.k_t > 0) e_raw.block(3, e.offset + e.k_f, 3, 3).setIdentity();
  }
  int rank = 0;
  if (offset > 0) {
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(e_raw, Eigen::ComputeFullU);
    const Eigen::VectorXd sv = svd.singularValues();
    for (Eigen::Index j = 0; j < sv.size(); ++j) {
      if (sv(j) > kRankTolerance * sv(0)) ++rank;
    }
    const Eigen::MatrixXd u = svd.matrixU().leftCols(rank);
    nlp->eq = u.transpose() * e_raw;
    nlp->eq_rhs = u.transpose() * b;
    for (int k = 0; k < rank; ++k) {
      nlp->eq.row(k) /= sv(k);
      nlp->eq_rhs(k) /= sv(k);
    }
  }
  int row = rank;
  for (Effector& e : nlp->eff) {
    if (e.k_f > 0) {
      e.row_b1 = row++;
      e.inv_b1 = 1.0 / e.a.norm();
    }
    if (e.has_b2) {
      e.row_b2 = row++;
      e.inv_b2 = 1.0 / e.bhat.norm();
    }
    if (e.k_t > 0) {
      e.row_b3 = row++;
      e.inv_b3 = 1.0 / e.c.norm();
    }
  }
  nlp->n_con = row;

  if (offset == 0 || rank == offset) {
    // The equalities fix every variable: the restricted applied wrench is the only point.
    for (Eigen::Index i = 0; i < n; ++i) {
      const Effector& e = nlp->eff[static_cast<size_t>(i)];
      const Vector3d f = h.col(i).head<3>();
      h_M->col(i).head<3>() = e.basis_f * (e.basis_f.transpose() * f);
      h_M->col(i).tail<3>() = e.k_t > 0 ? Vector3d(h.col(i).tail<3>()) : Vector3d::Zero();
    }
    result.success = true;
    return result;
  }

  const std::lock_guard<std::mutex> lock(IpoptMutex());
  if (Ipopt::IsNull(impl_->app)) {
    impl_->app = IpoptApplicationFactory();
    impl_->app->Options()->SetIntegerValue("print_level", 0);
    impl_->app->Options()->SetStringValue("sb", "yes");
    impl_->app->Options()->SetStringValue("hessian_approximation", "exact");
    impl_->app->Options()->SetStringValue("nlp_scaling_method", "none");
    impl_->app->Options()->SetStringValue("mu_strategy", "adaptive");
    // Ipopt relaxes bounds by this (absolute, scaled units) amount; 1e-10 keeps the geometric
    // violation of (19)–(21) two orders below the 1e-8 certificate.
    impl_->app->Options()->SetNumericValue("bound_relax_factor", 1e-10);
    // Warm stages of the ε continuation keep the previous point instead of pushing it 1e-3
    // into the interior (Ipopt's default).
    for (const char* option : {"warm_start_bound_push", "warm_start_slack_bound_push",
                               "warm_start_mult_bound_push"}) {
      impl_->app->Options()->SetNumericValue(option, 1e-9);
    }
    if (impl_->app->Initialize() != Ipopt::Solve_Succeeded) {
      result.message = "Ipopt initialisation failed";
      return result;
    }
  }
  auto options = impl_->app->Options();
  options->SetNumericValue("tol", settings.tolerance);
  options->SetNumericValue("constr_viol_tol", settings.tolerance);
  options->SetNumericValue("dual_inf_tol", settings.tolerance);
  options->SetNumericValue("compl_inf_tol", settings.tolerance);
  options->SetIntegerValue("max_iter", settings.max_iterations);
  // Continuation in ε: with ε = 1e-9 the smoothed norms are nearly kinked and Ipopt from a
  // cold start can use up its iteration limit. Each stage starts from the previous stage's
  // primal and dual solution with a small barrier parameter; the last stage uses ε itself.
  std::vector<double> stages;
  for (const double eps : {1e-2, 1e-4, 1e-6, 1e-8}) {
    if (eps > 10.0 * settings.smoothing) stages.push_back(eps);
  }
  stages.push_back(settings.smoothing);
  nlp->iterations = 0;
  Ipopt::ApplicationReturnStatus st = Ipopt::Internal_Error;
  for (size_t k = 0; k < stages.size(); ++k) {
    nlp->eps = stages[k];
    nlp->warm = k > 0 && nlp->x_opt.size() == offset;
    options->SetStringValue("warm_start_init_point", nlp->warm ? "yes" : "no");
    options->SetNumericValue("mu_init", nlp->warm ? 1e-2 * stages[k] : 0.1);
    st = impl_->app->OptimizeTNLP(nlp);
  }
  const auto succeeded = [](Ipopt::ApplicationReturnStatus status) {
    // Search_Direction_Becomes_Too_Small and Solved_To_Acceptable_Level occur at the smoothed
    // optimum when round-off stops progress; the point is returned and the caller certifies
    // (18)–(21) independently, so they count as success here.
    return status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level ||
           status == Ipopt::Search_Direction_Becomes_Too_Small;
  };
  if (!succeeded(st) && stages.size() > 1) {
    // A warm stage can stall where a cold start at the final ε does not: one cold solve.
    nlp->warm = false;
    options->SetStringValue("warm_start_init_point", "no");
    options->SetNumericValue("mu_init", 0.1);
    st = impl_->app->OptimizeTNLP(nlp);
  }
  result.iterations = nlp->iterations;
  result.dual_residual = nlp->dual_inf;
  if (nlp->x_opt.size() != offset) {
    result.message = "Ipopt returned no point (status " + std::to_string(static_cast<int>(st)) + ")";
    return result;
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    const Effector& e = nlp->eff[static_cast<size_t>(i)];
    h_M->col(i).head<3>() = sigma * nlp->Force(e, nlp->x_opt.data());
    h_M->col(i).tail<3>() = sigma * nlp->Torque(e, nlp->x_opt.data());
  }
  result.success = succeeded(st);
  if (!result.success) {
    result.message = "Ipopt status " + std::to_string(static_cast<int>(st));
  }
  return result;
}

}  // namespace wb
