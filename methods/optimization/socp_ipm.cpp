#include "methods/optimization/socp_ipm.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>

#include "framework/core/skew.hpp"

namespace wb {
namespace {

using Vector4 = Eigen::Vector4d;

// A norm below this fraction of the wrench scale σ counts as exactly zero: its ball is a point
// and becomes an equality. The restriction is always inside the true feasible set (0 and the
// projection of x onto a line through 0 lie on the ball ‖x_M − x/2‖ ≤ ‖x‖/2), so it never
// produces an implausible h_M; it only moves the optimum by O(1e-13 σ).
constexpr double kZeroNorm = 1e-13;
// Singular values of the grasp equalities below this fraction of the largest are directions
// that G does not constrain for the free variables (e.g. all forces fixed). The SVD of the
// 6 × 6 triangular factor resolves singular values down to ~1e-16 σ_max, so 1e-12 separates
// structural zeros from genuine (if small) ones reliably.
constexpr double kRankTolerance = 1e-12;

// Cone k of an effector: its 3 × 3 map (0: B_f, 1: S(r̂) B_f, 2: B_t), its sign σ_k, and the
// index of its epigraph variable in its block (−1: none). Cones 0–3 act on the force block.
constexpr int kMapOf[SocpIpm::kCones] = {0, 1, 0, 1, 2, 2};
constexpr double kSignOf[SocpIpm::kCones] = {-1.0, -1.0, 1.0, 1.0, -1.0, 1.0};
constexpr int kEpigraphOf[SocpIpm::kCones] = {3, 4, -1, -1, 3, -1};
constexpr bool OnForce(int k) { return k < 4; }

// J x with J = diag(1, −1, −1, −1).
// (A product with a constant sign vector: two packet multiplications, no lane shuffles.)
const Vector4 kJDiagonal(1.0, -1.0, -1.0, -1.0);
inline Vector4 JTimes(const Vector4& x) { return x.cwiseProduct(kJDiagonal); }
inline double JDot(const Vector4& a, const Vector4& b) { return a.dot(JTimes(b)); }
// Jordan product x ∘ y = (xᵀy, x₀ y₁ + y₀ x₁).
inline Vector4 JordanProduct(const Vector4& x, const Vector4& y) {
  Vector4 out;
  out(0) = x.dot(y);
  out.tail<3>() = x(0) * y.tail<3>() + y(0) * x.tail<3>();
  return out;
}
// u with λ ∘ u = v (λ in the interior).
inline Vector4 JordanSolve(const Vector4& lambda, const Vector4& v) {
  const double det = lambda(0) * lambda(0) - lambda.tail<3>().squaredNorm();
  Vector4 u;
  u(0) = (lambda(0) * v(0) - lambda.tail<3>().dot(v.tail<3>())) / det;
  u.tail<3>() = (v.tail<3>() - u(0) * lambda.tail<3>()) / lambda(0);
  return u;
}
// Distance of x outside the cone along e: inf{α : x + α e ∈ Q} (negative inside).
inline double ConeShift(const Vector4& x) { return x.tail<3>().norm() - x(0); }

// True when every column y_i of `v` (3 × n) is a nonnegative multiple of d = Σ y_i/‖Σ y_i‖ up
// to a perpendicular component of kZeroNorm σ, and Σ y_i ≠ 0 relative to σ.
bool SumCollapses(const Eigen::Ref<const Eigen::Matrix<double, 3, Eigen::Dynamic>>& v,
                  double sigma) {
  const Vector3d total = v.rowwise().sum();
  const double tn = total.norm();
  if (!(tn > kZeroNorm * sigma)) return false;
  const Vector3d d = total / tn;
  for (Eigen::Index i = 0; i < v.cols(); ++i) {
    const Vector3d y = v.col(i);
    const double along = d.dot(y);
    if ((y - along * d).norm() > kZeroNorm * sigma) return false;
    if (along < -kZeroNorm * sigma) return false;
  }
  return true;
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

void SocpIpm::Prepare(Eigen::Index n) {
  blocks_.assign(static_cast<size_t>(n), Block{});
  n_ = n;
  have_previous_ = false;
}

bool SocpIpm::Setup(const Positions& r, const Wrenches& h, const SocpIpmSettings& settings) {
  // Wrench scale σ: J is positively homogeneous and (18)–(21) scale with h, so solving for
  // h/σ and multiplying back is exact; it keeps 1e-9 N and 1e6 N problems at unit scale.
  double sigma = 0.0;
  for (Eigen::Index i = 0; i < n_; ++i) {
    const Vector3d f = h.col(i).head<3>();
    sigma = std::max({sigma, f.norm(), h.col(i).tail<3>().norm(), r.col(i).cross(f).norm()});
  }
  if (!(sigma > 0.0) || !std::isfinite(sigma)) return false;
  scale_ = sigma;

  const double w = settings.w;
  degree_ = 0;
  free_variables_ = 0;
  Vector6d b_raw = Vector6d::Zero();
  Matrix6d gram = Matrix6d::Zero();  // A Aᵀ of the grasp equalities
  h_norm_ = 1.0;
  c_norm_ = 0.0;
  // Collapsed force and torque sums. The first three rows of (18) are Σ f_M,i = f_o, and on
  // ball (19) d·f_M,i ≤ (d·f_i + ‖f_i‖)/2 for any unit d, with equality only at f_M,i = f_i
  // when f_i is a nonnegative multiple of d. So when every applied force is a nonnegative
  // multiple of d = f_o/‖f_o‖ (up to a component of kZeroNorm σ), f_M,i = f_i is the only
  // feasible choice and the feasible set has an empty interior in those variables; they are
  // fixed instead of handing the solver cones that touch the equalities only at their
  // boundary. Likewise for the torques once the forces are fixed (rows 4–6 of (18) reduce to
  // Σ t_M,i = Σ t_i and (21) is the same ball). [Donner2018 eq. 18, 19, 21]
  const bool forces_collapsed = SumCollapses(h.topRows<3>(), sigma);
  const bool torques_collapsed = forces_collapsed && SumCollapses(h.bottomRows<3>(), sigma);
  for (Eigen::Index i = 0; i < n_; ++i) {
    Block& bl = blocks_[static_cast<size_t>(i)];
    bl.h_in = h.col(i);
    const Vector3d ri = r.col(i);
    const Vector3d a = h.col(i).head<3>() / sigma;
    const Vector3d c = h.col(i).tail<3>() / sigma;
    const double rn = ri.norm();
    const Vector3d rhat = rn > 0.0 ? Vector3d(ri / rn) : Vector3d::Zero();
    const Vector3d bhat = rhat.cross(a);
    // (19) is the point f_M,i = f_i.
    const bool f_fixed = a.norm() <= kZeroNorm || forces_collapsed;
    // (20) is S(r_i) f_M,i = S(r_i) f_i: f_M,i = f_⊥ + r̂ z with f_⊥ = f_i − r̂ r̂ᵀ f_i.
    const bool line = !f_fixed && rn > 0.0 && bhat.norm() <= kZeroNorm;
    // (21) is the point t_M,i = t_i.
    const bool t_fixed = c.norm() <= kZeroNorm || torques_collapsed;
    const bool has_b2 = !f_fixed && !line && rn > 0.0;
    // Fixed parts: f_M,i = off_f + B_f z_f, t_M,i = off_t + B_t t. Keeping the applied value
    // (rather than 0) for a point ball keeps (18) exact and every ball satisfied exactly.
    bl.off_f = f_fixed ? a : (line ? Vector3d(a - rhat * rhat.dot(a)) : Vector3d::Zero());
    bl.off_t = t_fixed ? c : Vector3d::Zero();

    Matrix3d& basis_f = bl.map[0];
    Matrix3d& basis_t = bl.map[2];
    basis_f.setZero();
    if (!f_fixed) {
      if (line) {
        basis_f.col(0) = rhat;
      } else {
        basis_f.setIdentity();
      }
    }
    basis_t = t_fixed ? Matrix3d(Matrix3d::Zero()) : Matrix3d(Matrix3d::Identity());
    bl.map[1] = Skew(rhat) * basis_f;
    for (int j = 0; j < 3; ++j) bl.map_gram[j].noalias() = bl.map[j].transpose() * bl.map[j];
    bl.map_identity[0] = !f_fixed && !line;
    bl.map_identity[1] = false;
    bl.map_identity[2] = !t_fixed;

    bl.present[0] = !f_fixed;                              // K1
    bl.present[1] = settings.s != 0 && w > 0.0 && has_b2;  // K2
    bl.present[2] = !f_fixed;                              // B1
    bl.present[3] = has_b2;                                // B2
    bl.present[4] = w > 0.0 && !t_fixed;                   // K3
    bl.present[5] = !t_fixed;                              // B3
    // Cone rows s_k = h_k − G_k v (G_k from kMapOf, kSignOf, kEpigraphOf):
    for (auto& hc : bl.h_cone) hc.setZero();
    // K1: s = (u₁, f_M) with h = (0, off_f).
    bl.h_cone[0].tail<3>() = bl.off_f;
    // K2: s = (u₂, S(r̂) f_M).
    // B1: s = (‖f‖/2, f/2 − f_M) [Donner2018 eq. 19].
    bl.h_cone[2] << 0.5 * a.norm(), 0.5 * a - bl.off_f;
    // B2: s = (‖S(r̂) f‖/2, S(r̂) f/2 − S(r̂) f_M) [Donner2018 eq. 20 divided by ‖r_i‖].
    bl.h_cone[3] << 0.5 * bhat.norm(), 0.5 * bhat;
    // K3: s = (u₃, t_M).
    // B3: s = (‖t‖/2, t/2 − t_M) [Donner2018 eq. 21].
    bl.h_cone[5] << 0.5 * c.norm(), 0.5 * c;

    // Cost [Donner2018 eq. 17]: (1−w) u₁ + s w ‖r_i‖ u₂ + w u₃.
    bl.cost_f.setZero();
    bl.cost_t.setZero();
    if (bl.present[0]) bl.cost_f(3) = 1.0 - w;
    if (bl.present[1]) bl.cost_f(4) = w * rn;
    if (bl.present[4]) bl.cost_t(3) = w;
    c_norm_ += bl.cost_f.squaredNorm() + bl.cost_t.squaredNorm();

    bl.mask_f.setZero();
    bl.mask_t.setZero();
    int structure = 0;
    for (int j = 0; j < 3; ++j) {
      if (basis_f.col(j).squaredNorm() == 0.0) bl.mask_f(j) = 1.0;
      if (basis_t(j, j) == 0.0) bl.mask_t(j) = 1.0;
    }
    if (!bl.present[0]) bl.mask_f(3) = 1.0;
    if (!bl.present[1]) bl.mask_f(4) = 1.0;
    if (!bl.present[4]) bl.mask_t(3) = 1.0;
    free_variables_ += static_cast<int>(3.0 - bl.mask_f.head<3>().sum()) +
                       static_cast<int>(3.0 - bl.mask_t.head<3>().sum());
    for (int k = 0; k < kCones; ++k) {
      if (bl.present[k]) {
        ++degree_;
        structure |= 1 << k;
        h_norm_ = std::max(h_norm_, bl.h_cone[k].norm());
      }
    }
    structure |= (line ? 1 : 0) << kCones;
    bl.structure = structure;

    // Grasp rows of effector i [Donner2018 eq. 2, 18]: force rows B_f z, torque rows
    // S(r_i) B_f z + B_t t.
    bl.a_f.setZero();
    bl.a_t.setZero();
    bl.a_f.topRows<3>() = basis_f;
    bl.a_f.bottomRows<3>() = Skew(ri) * basis_f;
    bl.a_t.bottomRows<3>() = basis_t;
    // Right-hand side G h of the restricted data (feasible by h_M = projected h).
    const Vector3d a_free = a - bl.off_f;
    const Vector3d c_free = c - bl.off_t;
    b_raw.head<3>() += a_free;
    b_raw.tail<3>() += ri.cross(a_free) + c_free;

    gram.noalias() += bl.a_f * bl.a_f.transpose();
    gram.noalias() += bl.a_t * bl.a_t.transpose();
  }
  c_norm_ = std::max(1.0, std::sqrt(c_norm_));
  if (!OrthonormalizeByCholesky(gram)) OrthonormalizeBySvd();
  for (Eigen::Index i = 0; i < n_; ++i) {
    Block& bl = blocks_[static_cast<size_t>(i)];
    const Matrix63 af = transform_ * bl.a_f;
    const Matrix63 at = transform_ * bl.a_t;
    bl.a_f = af;
    bl.a_t = at;
  }
  b_.noalias() = transform_ * b_raw;
  h_norm_ = std::max(h_norm_, b_.norm());
  return true;
}

bool SocpIpm::OrthonormalizeByCholesky(const Matrix6d& gram) {
  // A Aᵀ = L Lᵀ, T = L⁻¹: T A has orthonormal rows. Used only when A is well conditioned, so
  // that squaring the condition number in A Aᵀ costs no accuracy that matters: the bound
  // κ(A)² ≤ ‖L‖²_F ‖L⁻¹‖²_F < 1e10 keeps T accurate to ~1e-6 relative, and T only
  // preconditions (T A x = T b is equivalent to A x = b for any invertible T).
  SmallCholesky<6> chol;
  if (!chol.Compute(gram)) return false;
  Matrix6d l_inv = Matrix6d::Identity();
  chol.ForwardInPlace(l_inv);
  const Matrix6d l = chol.MatrixL();
  if (!(l.squaredNorm() * l_inv.squaredNorm() < 1e10)) return false;
  transform_ = l_inv;
  untransform_ = l.transpose();
  row_mask_.setZero();
  rank_ = 6;
  return true;
}

void SocpIpm::OrthonormalizeBySvd() {
  // Incremental QR of Aᵀ over the effectors: [R; A_iᵀ] = Q [R'; 0].
  Matrix6d r_factor = Matrix6d::Zero();
  for (const Block& bl : blocks_) {
    Eigen::Matrix<double, 12, 6> stack;
    stack.topRows<6>() = r_factor;
    stack.middleRows<3>(6) = bl.a_f.transpose();
    stack.bottomRows<3>() = bl.a_t.transpose();
    Eigen::HouseholderQR<Eigen::Matrix<double, 12, 6>> qr(stack);
    r_factor = qr.matrixQR().topRows<6>().triangularView<Eigen::Upper>();
  }

  // A = Rᵀ Qᵀ = V Σ Uᵀ Qᵀ with R = U Σ Vᵀ: replace A by T A, T = Σ⁻¹ Vᵀ on the numerically
  // nonzero singular values, so the kept equalities have orthonormal rows.
  Eigen::JacobiSVD<Matrix6d> svd(r_factor, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vector6d sv = svd.singularValues();
  transform_.setZero();
  row_mask_.setZero();
  rank_ = 0;
  for (int j = 0; j < 6; ++j) {
    if (sv(j) > kRankTolerance * sv(0) && sv(0) > 0.0) {
      transform_.row(j) = svd.matrixV().col(j).transpose() / sv(j);
      untransform_.row(j) = sv(j) * svd.matrixV().col(j).transpose();
      ++rank_;
    } else {
      row_mask_(j) = 1.0;
      untransform_.row(j).setZero();
    }
  }
}

void SocpIpm::SetIdentityScaling() {
  for (Block& bl : blocks_) {
    for (int k = 0; k < kCones; ++k) {
      bl.beta[k] = 1.0;
      bl.inv_beta[k] = 1.0;
      bl.wbar[k] = Vector4(1.0, 0.0, 0.0, 0.0);
      bl.v[k] = bl.wbar[k];
      bl.lambda[k] = bl.z[k];
    }
  }
}

bool SocpIpm::ComputeScaling() {
  // Nesterov–Todd scaling of each cone (Vandenberghe, "The CVXOPT linear and quadratic cone
  // program solvers", Sec. 4): W = β (2 v vᵀ − J), W z = W⁻¹ s = λ.
  for (Block& bl : blocks_) {
    for (int k = 0; k < kCones; ++k) {
      if (!bl.present[k]) continue;
      const Vector4& s = bl.s[k];
      const Vector4& z = bl.z[k];
      const double ss = JDot(s, s);
      const double zz = JDot(z, z);
      if (!(ss > 0.0) || !(zz > 0.0) || !(s(0) > 0.0) || !(z(0) > 0.0)) return false;
      bl.s_jnorm2[k] = ss;
      bl.z_jnorm2[k] = zz;
      const double sn = std::sqrt(ss);
      const double zn = std::sqrt(zz);
      const Vector4 sb = s * (1.0 / sn);
      const Vector4 zb = z * (1.0 / zn);
      const double gamma = std::sqrt(0.5 * (1.0 + sb.dot(zb)));
      Vector4 wb = (sb + JTimes(zb)) * (0.5 / gamma);
      bl.wbar[k] = wb;
      bl.beta[k] = std::sqrt(sn / zn);
      bl.inv_beta[k] = 1.0 / bl.beta[k];
      bl.v[k] = (wb + Vector4(1.0, 0.0, 0.0, 0.0)) * (1.0 / std::sqrt(2.0 * (wb(0) + 1.0)));
      bl.lambda[k] = bl.beta[k] * (2.0 * bl.v[k] * bl.v[k].dot(z) - JTimes(z));
    }
  }
  return true;
}

namespace {
// W x, W⁻¹ x, W² x, W⁻² x for W = β (2 v vᵀ − J), W² = β² (2 w̄ w̄ᵀ − J); the inverses take
// 1/β (stored with the scaling, so that no solve divides).
inline Vector4 ApplyW(double beta, const Vector4& v, const Vector4& x) {
  return beta * (2.0 * v.dot(x) * v - JTimes(x));
}
inline Vector4 ApplyWInv(double inv_beta, const Vector4& v, const Vector4& x) {
  // W⁻¹ = β⁻¹ (2 J v vᵀ J − J) = β⁻¹ J (2 v vᵀ J − I).
  return inv_beta * JTimes(2.0 * JDot(v, x) * v - x);
}
inline Vector4 ApplyW2(double beta, const Vector4& wb, const Vector4& x) {
  return beta * beta * (2.0 * wb.dot(x) * wb - JTimes(x));
}
inline Vector4 ApplyWInv2(double inv_beta, const Vector4& wb, const Vector4& x) {
  return (inv_beta * inv_beta) * JTimes(2.0 * JDot(wb, x) * wb - x);
}
}  // namespace

inline void SocpIpm::ConeProducts(const Block& bl, const Vector5& x_f, const Vector4& x_t,
                                  Vector4 out[kCones]) {
  const Vector3d p[3] = {
      bl.map_identity[0] ? Vector3d(x_f.head<3>()) : Vector3d(bl.map[0] * x_f.head<3>()),
      bl.map[1] * x_f.head<3>(),
      bl.map_identity[2] ? Vector3d(x_t.head<3>()) : Vector3d(bl.map[2] * x_t.head<3>())};
  for (int k = 0; k < kCones; ++k) {
    if (!bl.present[k]) continue;
    const int e = kEpigraphOf[k];
    const double head = e < 0 ? 0.0 : (OnForce(k) ? x_f(e) : x_t(e));
    out[k] << kSignOf[k] * head, kSignOf[k] * p[kMapOf[k]];
  }
}

inline void SocpIpm::AddConeTransposes(const Block& bl, const Vector4 y[kCones], Vector5* x_f,
                                       Vector4* x_t) {
  Vector3d acc[3] = {Vector3d::Zero(), Vector3d::Zero(), Vector3d::Zero()};
  for (int k = 0; k < kCones; ++k) {
    if (!bl.present[k]) continue;
    acc[kMapOf[k]] += kSignOf[k] * y[k].tail<3>();
    const int e = kEpigraphOf[k];
    if (e >= 0) (OnForce(k) ? (*x_f)(e) : (*x_t)(e)) += kSignOf[k] * y[k](0);
  }
  if (bl.map_identity[0]) {
    x_f->head<3>() += acc[0];
  } else {
    x_f->head<3>().noalias() += bl.map[0].transpose() * acc[0];
  }
  x_f->head<3>().noalias() += bl.map[1].transpose() * acc[1];
  if (bl.map_identity[2]) {
    x_t->head<3>() += acc[2];
  } else {
    x_t->head<3>().noalias() += bl.map[2].transpose() * acc[2];
  }
}

namespace {
// Adds the lower triangle of c m mᵀ to *h.
inline void AddLowerRank1(double c, const Vector3d& m, Matrix3d* h) {
  for (int j = 0; j < 3; ++j) {
    const double cm = c * m(j);
    for (int i = j; i < 3; ++i) (*h)(i, j) += cm * m(i);
  }
}
}  // namespace

bool SocpIpm::Factor() {
  // H_i = Σ_k G_kᵀ W_k⁻² G_k with W_k⁻² = β_k⁻² (2 J w̄_k w̄_kᵀ J − J). For cone k with map M and
  // m = Mᵀ w̄_k,1 this is β⁻² (2 m mᵀ + MᵀM) on the 3-vector; an epigraph variable u adds
  // H_zu = −2 β⁻² w̄₀ m and H_uu = β⁻² (2 w̄₀² − 1). Eliminating u leaves
  // β⁻² (MᵀM − 2 m mᵀ / (2 w̄₀² − 1)) on the 3-vector (positive definite: ‖m‖² ≤ w̄₀² − 1).
  // Absent variables get a unit diagonal (they appear nowhere, so their step is zero).
  schur_.setZero();
  for (Block& bl : blocks_) {
    Matrix3d hf = bl.mask_f.head<3>().asDiagonal();
    Matrix3d ht = bl.mask_t.head<3>().asDiagonal();
    double gram_weight[3] = {0.0, 0.0, 0.0};  // Σ β⁻² of the cones on each map
    for (int k = 0; k < kCones; ++k) {
      if (!bl.present[k]) continue;
      const Vector4& wb = bl.wbar[k];
      const int j = kMapOf[k];
      const Vector3d m = bl.map_identity[j] ? Vector3d(wb.tail<3>())
                                            : Vector3d(bl.map[j].transpose() * wb.tail<3>());
      const double ib2 = bl.inv_beta[k] * bl.inv_beta[k];
      gram_weight[j] += ib2;
      double weight = 2.0 * ib2;
      if (kEpigraphOf[k] >= 0) {
        const double inv_huu = 1.0 / (2.0 * wb(0) * wb(0) - 1.0);
        weight = -2.0 * ib2 * inv_huu;
        bl.coupling[k] = (-2.0 * wb(0) * inv_huu) * m;       // H_zu / H_uu
        bl.inv_h_uu[k] = bl.beta[k] * bl.beta[k] * inv_huu;  // 1 / H_uu
      }
      AddLowerRank1(weight, m, OnForce(k) ? &hf : &ht);
    }
    for (int j = 0; j < 3; ++j) {
      Matrix3d& hj = j < 2 ? hf : ht;
      if (bl.map_identity[j]) {
        hj.diagonal().array() += gram_weight[j];
      } else if (gram_weight[j] != 0.0) {
        hj.noalias() += gram_weight[j] * bl.map_gram[j];
      }
    }
    if (!bl.llt_f.Compute(hf)) {
      hf.diagonal().array() += 1e-14 * hf.diagonal().maxCoeff();
      if (!bl.llt_f.Compute(hf)) return false;
    }
    if (!bl.llt_t.Compute(ht)) {
      ht.diagonal().array() += 1e-14 * ht.diagonal().maxCoeff();
      if (!bl.llt_t.Compute(ht)) return false;
    }
    // With Z = A L⁻ᵀ: A H⁻¹ Aᵀ = Z Zᵀ and A H⁻¹ = Z L⁻¹ (A acts on the 3-vectors only, so the
    // 3 × 3 Schur complements are the 3-vector blocks of H⁻¹); Z's columns are contiguous.
    bl.a_hinv_f = bl.a_f;
    bl.llt_f.RightForwardInPlace(bl.a_hinv_f);
    schur_.noalias() += bl.a_hinv_f * bl.a_hinv_f.transpose();
    bl.llt_f.RightBackwardInPlace(bl.a_hinv_f);
    bl.a_hinv_t = bl.a_t;
    bl.llt_t.RightForwardInPlace(bl.a_hinv_t);
    schur_.noalias() += bl.a_hinv_t * bl.a_hinv_t.transpose();
    bl.llt_t.RightBackwardInPlace(bl.a_hinv_t);
  }
  schur_.diagonal() += row_mask_;
  if (!schur_llt_.Compute(schur_)) {
    schur_.diagonal().array() += 1e-14 * schur_.diagonal().maxCoeff();
    if (!schur_llt_.Compute(schur_)) return false;
  }
  return true;
}

void SocpIpm::SolveReduced(bool correction, const Vector6d& by, Vector6d* dy) {
  // [0 Aᵀ Gᵀ; A 0 0; G 0 −W²] [dx; dy; dz] = [bx; by; bz]:
  // dz = W⁻²(G dx − bz), H dx + Aᵀ dy = bx + Gᵀ W⁻² bz, (A H⁻¹ Aᵀ) dy = A H⁻¹ r̃ − by.
  // H dx = r is solved by eliminating each epigraph variable u (u = (r_u − H_zuᵀ z) / H_uu).
  Vector6d rhs = -by;
  Vector4 tmp[kCones];
  for (Block& bl : blocks_) {
    Vector5& xf = correction ? bl.cx_f : bl.dx_f;
    Vector4& xt = correction ? bl.cx_t : bl.dx_t;
    xf = correction ? bl.ex_f : bl.bx_f;
    xt = correction ? bl.ex_t : bl.bx_t;
    for (int k = 0; k < kCones; ++k) {
      if (!bl.present[k]) continue;
      tmp[k] = ApplyWInv2(bl.inv_beta[k], bl.wbar[k], correction ? bl.ez[k] : bl.bz[k]);
    }
    AddConeTransposes(bl, tmp, &xf, &xt);
    xf = xf.cwiseProduct(Vector5::Ones() - bl.mask_f);
    xt = xt.cwiseProduct(Vector4::Ones() - bl.mask_t);
    Vector3d rz = xf.head<3>();
    Vector3d rt = xt.head<3>();
    for (int k = 0; k < kCones; ++k) {
      const int e = kEpigraphOf[k];
      if (!bl.present[k] || e < 0) continue;
      if (OnForce(k)) {
        rz -= xf(e) * bl.coupling[k];
      } else {
        rt -= xt(e) * bl.coupling[k];
      }
    }
    bl.llt_f.SolveInPlace(rz);
    bl.llt_t.SolveInPlace(rt);
    xf.head<3>() = rz;
    xt.head<3>() = rt;
    rhs.noalias() += bl.a_f * rz;
    rhs.noalias() += bl.a_t * rt;
  }
  rhs = rhs.cwiseProduct(Vector6d::Ones() - row_mask_);
  *dy = schur_llt_.Solve(rhs);
  for (Block& bl : blocks_) {
    Vector5& xf = correction ? bl.cx_f : bl.dx_f;
    Vector4& xt = correction ? bl.cx_t : bl.dx_t;
    xf.head<3>().noalias() -= bl.a_hinv_f.transpose() * *dy;
    xt.head<3>().noalias() -= bl.a_hinv_t.transpose() * *dy;
    for (int k = 0; k < kCones; ++k) {
      const int e = kEpigraphOf[k];
      if (!bl.present[k] || e < 0) continue;
      if (OnForce(k)) {
        xf(e) = xf(e) * bl.inv_h_uu[k] - bl.coupling[k].dot(xf.head<3>());
      } else {
        xt(e) = xt(e) * bl.inv_h_uu[k] - bl.coupling[k].dot(xt.head<3>());
      }
    }
    Vector4* gx = correction ? bl.gcx : bl.gdx;
    ConeProducts(bl, xf, xt, gx);
    for (int k = 0; k < kCones; ++k) {
      if (!bl.present[k]) continue;
      const Vector4& bz = correction ? bl.ez[k] : bl.bz[k];
      Vector4& dz = correction ? bl.cz[k] : bl.dz[k];
      dz = ApplyWInv2(bl.inv_beta[k], bl.wbar[k], gx[k] - bz);
    }
  }
}

void SocpIpm::SolveKkt(const Vector6d& by, Vector6d* dy, int refinement_steps) {
  SolveReduced(false, by, dy);
  if (refinement_steps <= 0) return;
  double rhs2 = by.squaredNorm();
  for (const Block& bl : blocks_) {
    rhs2 += bl.bx_f.squaredNorm() + bl.bx_t.squaredNorm();
    for (int k = 0; k < kCones; ++k) {
      if (bl.present[k]) rhs2 += ApplyWInv(bl.inv_beta[k], bl.v[k], bl.bz[k]).squaredNorm();
    }
  }
  rhs2 = std::max(rhs2, 1e-300);
  double prev_e2 = 0.0;
  Vector4 neg_dz[kCones];
  for (int step = 0; step < refinement_steps; ++step) {
    // Residual of the unreduced system.
    Vector6d ey = by;
    for (Block& bl : blocks_) {
      bl.ex_f = bl.bx_f;
      bl.ex_t = bl.bx_t;
      bl.ex_f.head<3>().noalias() -= bl.a_f.transpose() * *dy;
      bl.ex_t.head<3>().noalias() -= bl.a_t.transpose() * *dy;
      ey.noalias() -= bl.a_f * bl.dx_f.head<3>();
      ey.noalias() -= bl.a_t * bl.dx_t.head<3>();
      for (int k = 0; k < kCones; ++k) {
        if (!bl.present[k]) continue;
        neg_dz[k] = -bl.dz[k];
        bl.ez[k] = bl.bz[k] - bl.gdx[k] + ApplyW2(bl.beta[k], bl.wbar[k], bl.dz[k]);
      }
      AddConeTransposes(bl, neg_dz, &bl.ex_f, &bl.ex_t);
    }
    // Residual norm (z rows measured in W⁻¹-scaled units, where the system is balanced).
    double e2 = ey.cwiseProduct(Vector6d::Ones() - row_mask_).squaredNorm();
    for (Block& bl : blocks_) {
      e2 += bl.ex_f.cwiseProduct(Vector5::Ones() - bl.mask_f).squaredNorm() +
            bl.ex_t.cwiseProduct(Vector4::Ones() - bl.mask_t).squaredNorm();
      for (int k = 0; k < kCones; ++k) {
        if (bl.present[k]) e2 += ApplyWInv(bl.inv_beta[k], bl.v[k], bl.ez[k]).squaredNorm();
      }
    }
    // Stop when converged to round-off (relative residual 1e-13) or no longer contracting.
    if (e2 <= 1e-26 * rhs2 || (step > 0 && e2 > 0.25 * prev_e2)) break;
    prev_e2 = e2;
    Vector6d cy;
    SolveReduced(true, ey, &cy);
    *dy += cy;
    for (Block& bl : blocks_) {
      bl.dx_f += bl.cx_f;
      bl.dx_t += bl.cx_t;
      for (int k = 0; k < kCones; ++k) {
        if (!bl.present[k]) continue;
        bl.dz[k] += bl.cz[k];
        bl.gdx[k] += bl.gcx[k];
      }
    }
  }
}

void SocpIpm::ColdStartPoint() {
  // Least-squares start of CVXOPT `coneqp` with W = I: the primal point minimises ‖s‖ subject
  // to G x + s = h, A x = b; the dual point minimises ‖z‖ subject to Gᵀz + Aᵀy + c = 0; both
  // are shifted into the cone interior along e.
  SetIdentityScaling();
  Factor();  // H = GᵀG + masks is positive definite by construction.
  for (Block& bl : blocks_) {
    bl.bx_f.setZero();
    bl.bx_t.setZero();
    for (int k = 0; k < kCones; ++k) bl.bz[k] = bl.h_cone[k];
  }
  Vector6d dy;
  SolveKkt(b_, &dy, 1);
  double shift_s = -1.0;
  for (Block& bl : blocks_) {
    bl.x_f0 = bl.dx_f;
    bl.x_t0 = bl.dx_t;
    for (int k = 0; k < kCones; ++k) {
      bl.s0[k] = bl.present[k] ? Vector4(-bl.dz[k]) : Vector4::Zero();
      if (bl.present[k]) shift_s = std::max(shift_s, ConeShift(bl.s0[k]));
    }
  }
  for (Block& bl : blocks_) {
    bl.bx_f = -bl.cost_f;
    bl.bx_t = -bl.cost_t;
    for (int k = 0; k < kCones; ++k) bl.bz[k].setZero();
  }
  SolveKkt(Vector6d::Zero(), &y0_, 1);
  double shift_z = -1.0;
  for (Block& bl : blocks_) {
    for (int k = 0; k < kCones; ++k) {
      bl.z0[k] = bl.present[k] ? Vector4(bl.dz[k]) : Vector4::Zero();
      if (bl.present[k]) shift_z = std::max(shift_z, ConeShift(bl.z0[k]));
    }
  }
  const Vector4 e(1.0, 0.0, 0.0, 0.0);
  for (Block& bl : blocks_) {
    for (int k = 0; k < kCones; ++k) {
      if (!bl.present[k]) continue;
      if (shift_s >= 0.0) bl.s0[k] += (1.0 + shift_s) * e;
      if (shift_z >= 0.0) bl.z0[k] += (1.0 + shift_z) * e;
    }
  }
}

void SocpIpm::Residuals(double* pres, double* dres, double* gap, double* pcost, double* dcost) {
  r_y_ = -b_;
  double rx2 = 0.0, rz2 = 0.0;
  *gap = 0.0;
  *pcost = 0.0;
  *dcost = -b_.dot(y_);
  Vector4 gx[kCones];
  for (Block& bl : blocks_) {
    bl.r_xf = bl.cost_f;
    bl.r_xt = bl.cost_t;
    bl.r_xf.head<3>().noalias() += bl.a_f.transpose() * y_;
    bl.r_xt.head<3>().noalias() += bl.a_t.transpose() * y_;
    r_y_.noalias() += bl.a_f * bl.x_f.head<3>();
    r_y_.noalias() += bl.a_t * bl.x_t.head<3>();
    *pcost += bl.cost_f.dot(bl.x_f) + bl.cost_t.dot(bl.x_t);
    AddConeTransposes(bl, bl.z, &bl.r_xf, &bl.r_xt);
    ConeProducts(bl, bl.x_f, bl.x_t, gx);
    for (int k = 0; k < kCones; ++k) {
      if (!bl.present[k]) continue;
      bl.r_z[k] = gx[k] + bl.s[k] - bl.h_cone[k];
      rz2 += bl.r_z[k].squaredNorm();
      *gap += bl.s[k].dot(bl.z[k]);
      *dcost -= bl.h_cone[k].dot(bl.z[k]);
    }
    rx2 += bl.r_xf.squaredNorm() + bl.r_xt.squaredNorm();
  }
  r_y_ = r_y_.cwiseProduct(Vector6d::Ones() - row_mask_);
  *pres = std::max(r_y_.norm(), std::sqrt(rz2)) / h_norm_;
  *dres = std::sqrt(rx2) / c_norm_;
}

double SocpIpm::SlackStepAndMaxStep(double cap) {
  double step = cap;
  for (Block& bl : blocks_) {
    for (int k = 0; k < kCones; ++k) {
      if (!bl.present[k]) continue;
      // ds from the linearised primal equation G dx + ds = −r_z (rather than from the
      // complementarity row) so that solve errors never accumulate in the primal residual.
      bl.ds[k] = -bl.r_z[k] - bl.gdx[k];
      step = SocMaxStepKnown(bl.s[k], bl.s_jnorm2[k], bl.ds[k], step);
      step = SocMaxStepKnown(bl.z[k], bl.z_jnorm2[k], bl.dz[k], step);
    }
  }
  return step;
}

void SocpIpm::StartFromColdPoint() {
  y_ = y0_;
  for (Block& bl : blocks_) {
    bl.x_f = bl.x_f0;
    bl.x_t = bl.x_t0;
    for (int k = 0; k < kCones; ++k) {
      bl.s[k] = bl.s0[k];
      bl.z[k] = bl.z0[k];
    }
  }
}

SocpResult SocpIpm::Run(const SocpIpmSettings& settings, bool refine_always) {
  SocpResult best;
  best.status = SocpStatus::kNumericalError;
  best.primal_residual = best.dual_residual = best.duality_gap =
      std::numeric_limits<double>::infinity();
  double best_merit = std::numeric_limits<double>::infinity();
  bool best_acceptable = false;
  // On a stall, falls back to the best iterate when it is acceptable.
  auto finish = [&](SocpResult res) {
    if (res.status == SocpStatus::kOptimal) return res;
    if (best.primal_residual <= settings.acceptable_feasibility &&
        best.dual_residual <= settings.acceptable_feasibility &&
        best.duality_gap <= settings.acceptable_gap) {
      y_ = best_y_;
      for (Block& bl : blocks_) {
        bl.x_f = bl.best_x_f;
        bl.x_t = bl.best_x_t;
        for (int k = 0; k < kCones; ++k) {
          bl.s[k] = bl.best_s[k];
          bl.z[k] = bl.best_z[k];
        }
      }
      best.iterations = res.iterations;
      best.status = SocpStatus::kOptimal;
      return best;
    }
    return res;
  };
  SocpResult res;
  const Vector4 e(1.0, 0.0, 0.0, 0.0);
  for (int it = 0;; ++it) {
    double pres, dres, gap, pcost, dcost;
    Residuals(&pres, &dres, &gap, &pcost, &dcost);
    res.iterations = it;
    res.primal_residual = pres;
    res.dual_residual = dres;
    res.duality_gap = std::max(gap, std::abs(pcost - dcost)) / std::max(1.0, std::abs(pcost));
    res.cost = pcost;
    if (!std::isfinite(pres) || !std::isfinite(dres) || !std::isfinite(res.duality_gap)) {
      res.status = SocpStatus::kNumericalError;
      return finish(res);
    }
    if (pres <= settings.feasibility_tolerance && dres <= settings.feasibility_tolerance &&
        res.duality_gap <= settings.gap_tolerance) {
      res.status = SocpStatus::kOptimal;
      return res;
    }
    // The best iterate: acceptable ones (see SocpIpmSettings) rank before all others, then
    // by the largest ratio to the targets.
    const bool acceptable = pres <= settings.acceptable_feasibility &&
                            dres <= settings.acceptable_feasibility &&
                            res.duality_gap <= settings.acceptable_gap;
    const double merit =
        std::max({pres / settings.feasibility_tolerance, dres / settings.feasibility_tolerance,
                  res.duality_gap / settings.gap_tolerance});
    if ((acceptable && !best_acceptable) || (acceptable == best_acceptable && merit < best_merit)) {
      best_acceptable = acceptable;
      best_merit = merit;
      best = res;
      best_y_ = y_;
      for (Block& bl : blocks_) {
        bl.best_x_f = bl.x_f;
        bl.best_x_t = bl.x_t;
        for (int k = 0; k < kCones; ++k) {
          bl.best_s[k] = bl.s[k];
          bl.best_z[k] = bl.z[k];
        }
      }
    }
    // Round-off floor: once an acceptable iterate exists, a step that does not improve on it
    // means the directions are dominated by rounding error (the KKT system grows
    // ill-conditioned as s ∘ z → 0); further steps only degrade the iterate.
    if (best_acceptable && merit > best_merit) {
      res.status = SocpStatus::kMaxIterations;
      return finish(res);
    }
    if (it >= settings.max_iterations) {
      res.status = SocpStatus::kMaxIterations;
      return finish(res);
    }
    if (!ComputeScaling() || !Factor()) {
      res.status = SocpStatus::kNumericalError;
      return finish(res);
    }
    const double mu = gap / degree_;

    // Predictor (affine scaling): λ ∘ (W⁻¹ds + W dz) = −λ ∘ λ.
    for (Block& bl : blocks_) {
      bl.bx_f = -bl.r_xf;
      bl.bx_t = -bl.r_xt;
      for (int k = 0; k < kCones; ++k) {
        if (!bl.present[k]) continue;
        bl.rs[k] = -bl.lambda[k];  // λ ⋄ (−λ ∘ λ)
        bl.bz[k] = -bl.r_z[k] - ApplyW(bl.beta[k], bl.v[k], bl.rs[k]);
      }
    }
    // The affine direction only sets the centring parameter: no refinement.
    Vector6d dy;
    SolveKkt(-r_y_, &dy, 0);
    const double alpha = SlackStepAndMaxStep(1.0);
    double gap_aff = 0.0;
    for (Block& bl : blocks_) {
      for (int k = 0; k < kCones; ++k) {
        if (!bl.present[k]) continue;
        gap_aff += (bl.s[k] + alpha * bl.ds[k]).dot(bl.z[k] + alpha * bl.dz[k]);
        // W⁻¹ ds_a = −λ − W dz_a: the complementarity row of the affine system.
        bl.dz_a[k] = ApplyW(bl.beta[k], bl.v[k], bl.dz[k]);
        bl.ds_a[k] = -bl.lambda[k] - bl.dz_a[k];
      }
    }
    const double ratio = std::clamp(gap_aff / gap, 0.0, 1.0);
    const double sigma = ratio * ratio * ratio;  // Mehrotra's centring heuristic

    // Corrector: λ ∘ (W⁻¹ds + W dz) = −λ ∘ λ − (W⁻¹ds_a) ∘ (W dz_a) + σ μ e.
    for (Block& bl : blocks_) {
      for (int k = 0; k < kCones; ++k) {
        if (!bl.present[k]) continue;
        // λ ⋄ (−λ ∘ λ) = −λ, so only the second-order and centring terms need the solve.
        const Vector4 target = sigma * mu * e - JordanProduct(bl.ds_a[k], bl.dz_a[k]);
        bl.rs[k] = JordanSolve(bl.lambda[k], target) - bl.lambda[k];
        bl.bz[k] = -bl.r_z[k] - ApplyW(bl.beta[k], bl.v[k], bl.rs[k]);
      }
    }
    // Rounding error in the direction matters near the optimum, where the scaled KKT system
    // grows ill-conditioned; farther out the next iteration absorbs it.
    const bool refine = refine_always || res.duality_gap < 1e-6;
    SolveKkt(-r_y_, &dy, refine ? settings.refinement_steps : 0);
    double step = SlackStepAndMaxStep(1.0 / 0.99);
    step *= 0.99;
    if (!(step > 1e-14)) {
      res.status = SocpStatus::kNumericalError;
      return finish(res);
    }
    y_ += step * dy;
    for (Block& bl : blocks_) {
      bl.x_f += step * bl.dx_f;
      bl.x_t += step * bl.dx_t;
      for (int k = 0; k < kCones; ++k) {
        if (!bl.present[k]) continue;
        bl.s[k] += step * bl.ds[k];
        bl.z[k] += step * bl.dz[k];
      }
    }
  }
}

void SocpIpm::WriteSolution(const Positions& r, const Wrenches& h, bool trivial,
                            Wrenches* h_M) const {
  (void)r;
  for (Eigen::Index i = 0; i < n_; ++i) {
    const Block& bl = blocks_[static_cast<size_t>(i)];
    if (trivial) {
      // The unique feasible point: h itself (its free parts are fixed by (18)).
      h_M->col(i) = h.col(i);
    } else {
      h_M->col(i).head<3>() = scale_ * (bl.off_f + bl.map[0] * bl.x_f.head<3>());
      h_M->col(i).tail<3>() = scale_ * (bl.off_t + bl.map[2] * bl.x_t.head<3>());
    }
  }
}

SocpResult SocpIpm::Solve(const Positions& r, const Wrenches& h, const SocpIpmSettings& settings,
                          bool warm, Wrenches* h_M) {
  SocpResult res;
  if (!Setup(r, h, settings)) {
    // All applied norms zero: h_M = 0 is the only feasible point.
    h_M->setZero();
    res.status = SocpStatus::kOptimal;
    res.trivial = true;
    have_previous_ = false;
    return res;
  }
  if (free_variables_ == rank_ || degree_ == 0) {
    // (18) leaves no freedom: the projected applied wrench is the unique feasible point (e.g.
    // n = 1, or every effector but one fixed by a zero ball) and thus optimal.
    WriteSolution(r, h, true, h_M);
    res.status = SocpStatus::kOptimal;
    res.trivial = true;
    have_previous_ = false;
    return res;
  }

  bool use_warm = warm && have_previous_;
  if (use_warm) {
    for (const Block& bl : blocks_) {
      if (bl.structure != bl.prev_structure) {
        use_warm = false;
        break;
      }
    }
  }
  // The cold start point costs one factorisation and two KKT solves: computed only when a
  // run starts from it or blends it in.
  bool have_cold_start = false;
  if (!use_warm || settings.warm_blend > 0.0) {
    ColdStartPoint();
    have_cold_start = true;
  }
  int iterations = 0;
  if (use_warm) {
    // Previous solution (rescaled to this σ) blended with this problem's cold start point;
    // the slacks are recomputed from the new data (s = h − G x, so the cone rows of the
    // primal residual vanish) and s and z are moved a margin τ into their cones along e. The
    // previous optimum is strictly complementary but sits on the cone boundaries (s ∘ z ≈ 0
    // with one factor ≈ 0); the margin re-centres each pair at μ ≈ τ ‖·‖, far below the cold
    // start's μ ≈ 1, so the run starts well centred close to the new optimum.
    const double theta = settings.warm_blend;
    // The previous optimum sits on cone boundaries; the farther the data moved, the farther
    // the new optimum lies from it, and the deeper the start must be to stay centred.
    double change = 0.0;
    for (const Block& bl : blocks_) change = std::max(change, (bl.h_in - bl.prev_h).norm());
    const double tau =
        std::max(settings.warm_margin, settings.warm_margin_per_change * change / scale_);
    const double rescale = prev_scale_ / scale_;
    y_ = untransform_ * prev_y_;
    if (theta > 0.0) y_ = (1.0 - theta) * y_ + theta * y0_;
    // The previous x violates this problem's equalities A x = b only by the change of b (and
    // of A); since the kept rows of A are orthonormal, x + Aᵀ(b − A x) satisfies them.
    Vector6d eq_residual = b_;
    for (Block& bl : blocks_) {
      bl.x_f = rescale * bl.prev_x_f;
      bl.x_t = rescale * bl.prev_x_t;
      if (theta > 0.0) {
        bl.x_f = (1.0 - theta) * bl.x_f + theta * bl.x_f0;
        bl.x_t = (1.0 - theta) * bl.x_t + theta * bl.x_t0;
      }
      eq_residual.noalias() -= bl.a_f * bl.x_f.head<3>();
      eq_residual.noalias() -= bl.a_t * bl.x_t.head<3>();
    }
    eq_residual = eq_residual.cwiseProduct(Vector6d::Ones() - row_mask_);
    Vector4 gx[kCones];
    for (Block& bl : blocks_) {
      bl.x_f.head<3>().noalias() += bl.a_f.transpose() * eq_residual;
      bl.x_t.head<3>().noalias() += bl.a_t.transpose() * eq_residual;
      ConeProducts(bl, bl.x_f, bl.x_t, gx);
      for (int k = 0; k < kCones; ++k) {
        if (!bl.present[k]) {
          bl.s[k].setZero();
          bl.z[k].setZero();
          continue;
        }
        bl.s[k] = bl.h_cone[k] - gx[k];
        bl.z[k] = bl.prev_z[k];
        if (theta > 0.0) bl.z[k] = (1.0 - theta) * bl.z[k] + theta * bl.z0[k];
        bl.s[k](0) += std::max(0.0, tau + ConeShift(bl.s[k]));
        bl.z[k](0) += std::max(0.0, tau + ConeShift(bl.z[k]));
      }
    }
    res = Run(settings, false);
    res.warm_started = true;
  }
  if (!use_warm || res.status != SocpStatus::kOptimal) {
    iterations = use_warm ? res.iterations : 0;  // the failed warm run's share
    if (!have_cold_start) ColdStartPoint();
    // A cold run refines the corrector only near the optimum; if that fails, one more cold
    // run refines every solve (the KKT system of badly scaled costs, e.g. w → 1, is
    // ill-conditioned from the start).
    for (const bool refine_always : {false, true}) {
      StartFromColdPoint();
      res = Run(settings, refine_always);
      res.warm_started = false;
      iterations += res.iterations;
      if (res.status == SocpStatus::kOptimal) break;
    }
    res.iterations = iterations;
  }
  WriteSolution(r, h, false, h_M);
  if (res.status == SocpStatus::kOptimal) {
    prev_scale_ = scale_;
    prev_y_ = transform_.transpose() * y_;
    for (Block& bl : blocks_) {
      bl.prev_x_f = bl.x_f;
      bl.prev_x_t = bl.x_t;
      for (int k = 0; k < kCones; ++k) {
        bl.prev_s[k] = bl.s[k];
        bl.prev_z[k] = bl.z[k];
      }
      bl.prev_structure = bl.structure;
      bl.prev_h = bl.h_in;
    }
    have_previous_ = true;
  } else {
    have_previous_ = false;
  }
  return res;
}

}  // namespace wb
