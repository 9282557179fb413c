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

// Cone slot k of a block (SocpIpm::kSlots): its 3 × 3 map (0: B_f or B_t, 1: S(r̂) B_f), its
// sign σ_k (−1 for the epigraph cones K1, K2, K3; +1 for the balls) and its epigraph variable
// as an index among the block's two (−1: none; the variable is 3 + that index).
constexpr int kMapOf[SocpIpm::kSlots] = {0, 1, 0, 1};
constexpr double kSignOf[SocpIpm::kSlots] = {-1.0, -1.0, 1.0, 1.0};
constexpr int kEpigraphOf[SocpIpm::kSlots] = {0, 1, -1, -1};
// The effector's cone (0–5: K1, K2, B1, B2, K3, B3) in slot k of its force block and of its
// torque block (−1: the slot is absent).
constexpr int kForceCone[SocpIpm::kSlots] = {0, 1, 2, 3};
constexpr int kTorqueCone[SocpIpm::kSlots] = {4, -1, 5, -1};
// Index of entry (i, j), i ≥ j, of a lower triangle stored row by row (00, 10, 11, 20, ...).
constexpr int Lower(int i, int j) { return i * (i + 1) / 2 + j; }

// J-inner product xᵀ J y with J = diag(1, −1, −1, −1).
inline double JDot(const Vector4& a, const Vector4& b) {
  return a(0) * b(0) - a.tail<3>().dot(b.tail<3>());
}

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
  // Constructed in place (value-initialised: the packs start at zero).
  effectors_.clear();
  effectors_.resize(static_cast<size_t>(n));
  lanes_.clear();
  lanes_.resize(static_cast<size_t>((2 * n + lanes::kWidth - 1) / lanes::kWidth));
  n_ = n;
  have_previous_ = false;
}

WB_LANES_MULTIVERSION bool SocpIpm::Setup(const Positions& r, const Wrenches& h,
                                          const SocpIpmSettings& settings) {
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
    Effector& bl = effectors_[static_cast<size_t>(i)];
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

    bl.present[0] = !f_fixed;                              // K1
    bl.present[1] = settings.s != 0 && w > 0.0 && has_b2;  // K2
    bl.present[2] = !f_fixed;                              // B1
    bl.present[3] = has_b2;                                // B2
    bl.present[4] = w > 0.0 && !t_fixed;                   // K3
    bl.present[5] = !t_fixed;                              // B3
    // Cone rows s_k = h_k − G_k v (G_k as described at SocpIpm::Effector):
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
    Effector& bl = effectors_[static_cast<size_t>(i)];
    const Matrix63 af = transform_ * bl.a_f;
    const Matrix63 at = transform_ * bl.a_t;
    bl.a_f = af;
    bl.a_t = at;
  }
  b_.noalias() = transform_ * b_raw;
  h_norm_ = std::max(h_norm_, b_.norm());
  return true;
}

WB_LANES_MULTIVERSION bool SocpIpm::OrthonormalizeByCholesky(const Matrix6d& gram) {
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
  for (const Effector& bl : effectors_) {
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

// The lane helpers below take and return packs by value; they are always inlined, so the note
// that a 32-byte vector argument's ABI depends on AVX does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace {
using lanes::Mask;
using lanes::Pack;
using lanes::Splat;

[[gnu::always_inline]] inline Pack Dot4(const Pack* a, const Pack* b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
}
// xᵀ J y.
[[gnu::always_inline]] inline Pack JDot4(const Pack* a, const Pack* b) {
  return a[0] * b[0] - (a[1] * b[1] + a[2] * b[2] + a[3] * b[3]);
}
// Distance of x outside the cone along e: inf{α : x + α e ∈ Q} (negative inside).
[[gnu::always_inline]] inline Pack ConeShift(const Pack* x) {
  return lanes::Sqrt(x[1] * x[1] + x[2] * x[2] + x[3] * x[3]) - x[0];
}

// W x, W⁻¹ x and W⁻² x for W = β (2 v vᵀ − J), W² = β² (2 w̄ w̄ᵀ − J); the inverses take
// 1/β (stored with the scaling, so that no solve divides). `out` may alias `x`.
[[gnu::always_inline]] inline void ApplyW(Pack beta, const Pack* v, const Pack* x, Pack* out) {
  const Pack t = 2.0 * Dot4(v, x);
  out[0] = beta * (t * v[0] - x[0]);
  for (int c = 1; c < 4; ++c) out[c] = beta * (t * v[c] + x[c]);
}
[[gnu::always_inline]] inline void ApplyWInv(Pack inv_beta, const Pack* v, const Pack* x,
                                             Pack* out) {
  // W⁻¹ = β⁻¹ (2 J v vᵀ J − J) = β⁻¹ J (2 v vᵀ J − I).
  const Pack t = 2.0 * JDot4(v, x);
  out[0] = inv_beta * (t * v[0] - x[0]);
  for (int c = 1; c < 4; ++c) out[c] = inv_beta * (x[c] - t * v[c]);
}
[[gnu::always_inline]] inline void ApplyWInv2(Pack inv_beta, const Pack* wb, const Pack* x,
                                              Pack* out) {
  const Pack ib2 = inv_beta * inv_beta;
  const Pack t = 2.0 * JDot4(wb, x);
  out[0] = ib2 * (t * wb[0] - x[0]);
  for (int c = 1; c < 4; ++c) out[c] = ib2 * (x[c] - t * wb[c]);
}

// SocMaxStep lane by lane, for x in the interior with c = xᵀ J x known: the smallest of `cap`
// and the step at which x + α d leaves the cone.
[[gnu::always_inline]] inline Pack SocMaxStepLanes(const Pack* x, Pack c, const Pack* d, Pack cap) {
  const Pack zero = Splat(0.0);
  const Pack a = JDot4(d, d);
  const Pack b = JDot4(x, d);
  const Pack disc = b * b - a * c;
  const Pack root = lanes::Sqrt(lanes::Max(disc, zero));
  // One division: each lane takes one of the two quotients.
  const Mask negative = b < zero;
  const Pack alpha = lanes::Select(negative, c, b + root) / lanes::Select(negative, root - b, -a);
  // q grows for α > 0, or a > 0, b < 0 and no real root: no limit.
  const Mask unlimited = ((a >= zero) & (b >= zero)) | ~(disc >= zero);
  return lanes::Select(unlimited, cap, lanes::Min(cap, alpha));
}

// Lane-wise Cholesky factor of the 3 × 3 lower triangle h (00, 10, 11, 20, 21, 22) into l (same
// layout) and the inverse diagonal; returns the lanes whose pivots were positive and finite.
[[gnu::always_inline]] inline Mask Cholesky3(const Pack* h, Pack* l, Pack* inv_d) {
  const Pack zero = Splat(0.0);
  const Pack inf = Splat(std::numeric_limits<double>::infinity());
  const Pack d0 = h[0];
  l[0] = lanes::Sqrt(d0);
  inv_d[0] = 1.0 / l[0];
  l[1] = h[1] * inv_d[0];
  l[3] = h[3] * inv_d[0];
  const Pack d1 = h[2] - l[1] * l[1];
  l[2] = lanes::Sqrt(d1);
  inv_d[1] = 1.0 / l[2];
  l[4] = (h[4] - l[3] * l[1]) * inv_d[1];
  const Pack d2 = h[5] - l[3] * l[3] - l[4] * l[4];
  l[5] = lanes::Sqrt(d2);
  inv_d[2] = 1.0 / l[5];
  return (d0 > zero) & (d0 < inf) & (d1 > zero) & (d1 < inf) & (d2 > zero) & (d2 < inf);
}

// Factors h lane-wise; a lane that fails is retried with 1e-14 of its largest diagonal entry
// added to its diagonal. Returns false when a lane still fails.
[[gnu::always_inline]] inline bool FactorLanes3(Pack* h, Pack* l, Pack* inv_d) {
  const Mask ok = Cholesky3(h, l, inv_d);
  if (lanes::All(ok)) return true;
  const Pack shift =
      lanes::Select(ok, Splat(0.0), 1e-14 * lanes::Max(lanes::Max(h[0], h[2]), h[5]));
  h[0] += shift;
  h[2] += shift;
  h[5] += shift;
  return lanes::All(Cholesky3(h, l, inv_d));
}

// Solves L Lᵀ x = r in place (l, inv_d from Cholesky3).
[[gnu::always_inline]] inline void Solve3(const Pack* l, const Pack* inv_d, Pack* r) {
  const Pack y0 = r[0] * inv_d[0];
  const Pack y1 = (r[1] - l[1] * y0) * inv_d[1];
  const Pack y2 = (r[2] - l[3] * y0 - l[4] * y1) * inv_d[2];
  r[2] = y2 * inv_d[2];
  r[1] = (y1 - l[4] * r[2]) * inv_d[1];
  r[0] = (y0 - l[1] * r[1] - l[3] * r[2]) * inv_d[0];
}

// Row r of a 6 × 3 pack matrix times the head x: (M x)_r, summed in column order.
[[gnu::always_inline]] inline Pack RowTimes(const Pack (&m)[6][3], int r, const Pack* x) {
  return m[r][0] * x[0] + m[r][1] * x[1] + m[r][2] * x[2];
}

// Column c of a 6 × 3 pack matrix times y: (Mᵀ y)_c, summed in row order.
[[gnu::always_inline]] inline Pack ColumnTimes(const Pack (&m)[6][3], int c, const Pack* y) {
  Pack acc = m[0][c] * y[0];
#pragma GCC unroll 6
  for (int r = 1; r < 6; ++r) acc += m[r][c] * y[r];
  return acc;
}
}  // namespace

WB_LANES_MULTIVERSION void SocpIpm::PackLanes() {
  const int width = lanes::kWidth;
  const size_t n = effectors_.size();
  for (size_t p = 0; p < lanes_.size(); ++p) {
    Lanes& ln = lanes_[p];
    for (int k = 0; k < kSlots; ++k) ln.any[k] = false;
    for (int j = 0; j < 2; ++j) {
      ln.identity[j] = j == 0;
      ln.map_used[j] = false;
    }
    for (int l = 0; l < width; ++l) {
      // Block q: the force block of effector q for q < n, else the torque block of q − n.
      const size_t q = p * width + static_cast<size_t>(l);
      if (q >= 2 * n) {
        // Padding: every cone and variable absent. Map 0 is taken as the identity (any map
        // gives zero products at sign 0), so that a pack of identity maps stays one.
        for (int j = 0; j < 2; ++j) {
          const double d = j == 0 ? 1.0 : 0.0;
          for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) ln.map[j][r][c][l] = r == c ? d : 0.0;
            for (int c = 0; c <= r; ++c) ln.gram[j][Lower(r, c)][l] = r == c ? d : 0.0;
          }
        }
        for (int k = 0; k < kSlots; ++k) {
          ln.present[k][l] = 0.0;
          ln.sign[k][l] = 0.0;
          for (int c = 0; c < 4; ++c) ln.h_cone[k][c][l] = c == 0 ? 1.0 : 0.0;
        }
        for (Pack& x : ln.keep) x[l] = 0.0;
        for (Pack& x : ln.cost_u) x[l] = 0.0;
        for (auto& row : ln.a)
          for (Pack& x : row) x[l] = 0.0;
        continue;
      }
      const bool force = q < n;
      const Effector& ef = effectors_[force ? q : q - n];
      const Matrix3d maps[2] = {force ? ef.map[0] : ef.map[2],
                                force ? ef.map[1] : Matrix3d(Matrix3d::Zero())};
      for (int j = 0; j < 2; ++j) {
        const Matrix3d gram = maps[j].transpose() * maps[j];
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) ln.map[j][r][c][l] = maps[j](r, c);
          for (int c = 0; c <= r; ++c) ln.gram[j][Lower(r, c)][l] = gram(r, c);
        }
      }
      if (maps[0] != Matrix3d::Identity()) ln.identity[0] = false;
      for (int k = 0; k < kSlots; ++k) {
        const int cone = force ? kForceCone[k] : kTorqueCone[k];
        const bool present = cone >= 0 && ef.present[cone];
        if (present) {
          ln.any[k] = true;
          ln.map_used[kMapOf[k]] = true;
        }
        ln.present[k][l] = present ? 1.0 : 0.0;
        ln.sign[k][l] = present ? kSignOf[k] : 0.0;
        for (int c = 0; c < 4; ++c) {
          ln.h_cone[k][c][l] = present ? ef.h_cone[cone](c) : (c == 0 ? 1.0 : 0.0);
        }
      }
      for (int c = 0; c < 4; ++c) {
        ln.keep[c][l] = 1.0 - (force ? ef.mask_f(c) : ef.mask_t(c));
      }
      ln.keep[4][l] = force ? 1.0 - ef.mask_f(4) : 0.0;
      ln.cost_u[0][l] = force ? ef.cost_f(3) : ef.cost_t(3);
      ln.cost_u[1][l] = force ? ef.cost_f(4) : 0.0;
      for (int r = 0; r < 6; ++r) {
        for (int c = 0; c < 3; ++c) ln.a[r][c][l] = force ? ef.a_f(r, c) : ef.a_t(r, c);
      }
    }
  }
}

void SocpIpm::SetIdentityScaling() {
  const Pack one = Splat(1.0), zero = Splat(0.0);
  for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      ln.beta[k] = one;
      ln.inv_beta[k] = one;
#pragma GCC unroll 16
      for (int c = 0; c < 4; ++c) {
        ln.wbar.c[k][c] = c == 0 ? one : zero;
        ln.v.c[k][c] = ln.wbar.c[k][c];
        ln.lambda.c[k][c] = ln.z.c[k][c];
      }
    }
  }
}

WB_LANES_MULTIVERSION bool SocpIpm::ComputeScaling() {
  // Nesterov–Todd scaling of each cone (Vandenberghe, "The CVXOPT linear and quadratic cone
  // program solvers", Sec. 4): W = β (2 v vᵀ − J), W z = W⁻¹ s = λ.
  const Pack zero = Splat(0.0);
  for (Lanes& ln : lanes_) {
    Mask ok = zero == zero;
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.any[k]) continue;
      const Pack* s = ln.s.c[k];
      const Pack* z = ln.z.c[k];
      const Pack ss = JDot4(s, s);
      const Pack zz = JDot4(z, z);
      ok &= (ss > zero) & (zz > zero) & (s[0] > zero) & (z[0] > zero);
      ln.s_jnorm2[k] = ss;
      ln.z_jnorm2[k] = zz;
      const Pack sn = lanes::Sqrt(ss);
      const Pack zn = lanes::Sqrt(zz);
      const Pack inv_sn = 1.0 / sn;
      const Pack inv_zn = 1.0 / zn;
      Pack sb[4], zb[4];
#pragma GCC unroll 16
      for (int c = 0; c < 4; ++c) {
        sb[c] = s[c] * inv_sn;
        zb[c] = z[c] * inv_zn;
      }
      const Pack gamma = lanes::Sqrt(0.5 * (1.0 + Dot4(sb, zb)));
      const Pack half_inv_gamma = 0.5 / gamma;
      Pack* wb = ln.wbar.c[k];
      wb[0] = (sb[0] + zb[0]) * half_inv_gamma;
#pragma GCC unroll 16
      for (int c = 1; c < 4; ++c) wb[c] = (sb[c] - zb[c]) * half_inv_gamma;
      ln.beta[k] = lanes::Sqrt(sn / zn);
      ln.inv_beta[k] = 1.0 / ln.beta[k];
      const Pack inv_norm = 1.0 / lanes::Sqrt(2.0 * (wb[0] + 1.0));
      Pack* v = ln.v.c[k];
      v[0] = (wb[0] + 1.0) * inv_norm;
#pragma GCC unroll 16
      for (int c = 1; c < 4; ++c) v[c] = wb[c] * inv_norm;
      ApplyW(ln.beta[k], v, z, ln.lambda.c[k]);
    }
    if (!lanes::All(ok)) return false;
  }
  return true;
}

[[gnu::always_inline]] inline void SocpIpm::ConeProducts(const Lanes& ln, const Vars& x,
                                                         Cones* out) {
  Pack p[2][3] = {};
#pragma GCC unroll 2
  for (int j = 0; j < 2; ++j) {
    if (!ln.map_used[j]) continue;
#pragma GCC unroll 3
    for (int r = 0; r < 3; ++r) {
      p[j][r] = ln.identity[j] ? x.v[r]
                               : ln.map[j][r][0] * x.v[0] + ln.map[j][r][1] * x.v[1] +
                                     ln.map[j][r][2] * x.v[2];
    }
  }
#pragma GCC unroll 4
  for (int k = 0; k < kSlots; ++k) {
    if (!ln.any[k]) continue;
    const int e = kEpigraphOf[k];
    out->c[k][0] = e < 0 ? Splat(0.0) : ln.sign[k] * x.v[3 + e];
#pragma GCC unroll 3
    for (int r = 0; r < 3; ++r) out->c[k][1 + r] = ln.sign[k] * p[kMapOf[k]][r];
  }
}

[[gnu::always_inline]] inline void SocpIpm::AddConeTransposes(const Lanes& ln, const Cones& y,
                                                              Vars* x) {
  Pack acc[2][3] = {};
#pragma GCC unroll 4
  for (int k = 0; k < kSlots; ++k) {
    if (!ln.any[k]) continue;
    const int j = kMapOf[k];
#pragma GCC unroll 3
    for (int r = 0; r < 3; ++r) acc[j][r] += ln.sign[k] * y.c[k][1 + r];
    const int e = kEpigraphOf[k];
    if (e >= 0) x->v[3 + e] += ln.sign[k] * y.c[k][0];
  }
#pragma GCC unroll 2
  for (int j = 0; j < 2; ++j) {
    if (!ln.map_used[j]) continue;
#pragma GCC unroll 3
    for (int c = 0; c < 3; ++c) {
      x->v[c] += ln.identity[j] ? acc[j][c]
                                : ln.map[j][0][c] * acc[j][0] + ln.map[j][1][c] * acc[j][1] +
                                      ln.map[j][2][c] * acc[j][2];
    }
  }
}

WB_LANES_MULTIVERSION bool SocpIpm::Factor() {
  // H = Σ_k G_kᵀ W_k⁻² G_k per block with W_k⁻² = β_k⁻² (2 J w̄_k w̄_kᵀ J − J). For cone k with
  // map M and m = Mᵀ w̄_k,1 this is β⁻² (2 m mᵀ + MᵀM) on the head; an epigraph variable u adds
  // H_zu = −2 β⁻² w̄₀ m and H_uu = β⁻² (2 w̄₀² − 1). Eliminating u leaves
  // β⁻² (MᵀM − 2 m mᵀ / (2 w̄₀² − 1)) on the head (positive definite: ‖m‖² ≤ w̄₀² − 1).
  // Absent variables get a unit diagonal (they appear nowhere, so their step is zero).
  const Pack one = Splat(1.0), zero = Splat(0.0);
  Pack schur[21];
  for (Pack& x : schur) x = zero;
  for (Lanes& ln : lanes_) {
    Pack h[6] = {one - ln.keep[0], zero, one - ln.keep[1], zero, zero, one - ln.keep[2]};
    Pack gram_weight[2] = {zero, zero};  // Σ β⁻² of the cones on each map
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      const int e = kEpigraphOf[k];
      if (!ln.any[k]) {
        // An unused epigraph variable stays at zero: no coupling, zero inverse.
        if (e >= 0) {
          for (int r = 0; r < 3; ++r) ln.coupling[e][r] = zero;
          ln.inv_h_uu[e] = zero;
        }
        continue;
      }
      const int j = kMapOf[k];
      const Pack* wb = ln.wbar.c[k];
      Pack m[3];
#pragma GCC unroll 16
      for (int r = 0; r < 3; ++r) {
        m[r] = ln.identity[j]
                   ? wb[1 + r]
                   : ln.map[j][0][r] * wb[1] + ln.map[j][1][r] * wb[2] + ln.map[j][2][r] * wb[3];
      }
      const Pack ib2 = ln.inv_beta[k] * ln.inv_beta[k] * ln.present[k];
      gram_weight[j] += ib2;
      Pack weight = 2.0 * ib2;
      if (e >= 0) {
        const Pack inv_huu = 1.0 / (2.0 * wb[0] * wb[0] - 1.0);
        weight = -2.0 * ib2 * inv_huu;
        const Pack c = -2.0 * wb[0] * inv_huu;
#pragma GCC unroll 16
        for (int r = 0; r < 3; ++r) ln.coupling[e][r] = c * m[r];  // H_zu / H_uu
        ln.inv_h_uu[e] = ln.beta[k] * ln.beta[k] * inv_huu;        // 1 / H_uu
      }
#pragma GCC unroll 16
      for (int c = 0; c < 3; ++c) {
        const Pack wm = weight * m[c];
        for (int r = c; r < 3; ++r) h[Lower(r, c)] += wm * m[r];
      }
    }
    for (int j = 0; j < 2; ++j) {
      if (!ln.map_used[j]) continue;
      if (ln.identity[j]) {
        h[0] += gram_weight[j];
        h[2] += gram_weight[j];
        h[5] += gram_weight[j];
        continue;
      }
#pragma GCC unroll 16
      for (int q = 0; q < 6; ++q) h[q] += gram_weight[j] * ln.gram[j][q];
    }
    if (!FactorLanes3(h, ln.l, ln.inv_d)) return false;
    // With Z = A L⁻ᵀ: A H⁻¹ Aᵀ = Z Zᵀ and A H⁻¹ = Z L⁻¹ (A acts on the heads only, so the
    // 3 × 3 Schur complement is the head block of H⁻¹).
    Pack zr[6][3];
    const Pack* l = ln.l;
    const Pack* id = ln.inv_d;
#pragma GCC unroll 16
    for (int r = 0; r < 6; ++r) {
      const Pack* a = ln.a[r];
      Pack* z = zr[r];
      z[0] = a[0] * id[0];
      z[1] = (a[1] - l[1] * z[0]) * id[1];
      z[2] = (a[2] - l[3] * z[0] - l[4] * z[1]) * id[2];
      Pack* w = ln.a_hinv[r];
      w[2] = z[2] * id[2];
      w[1] = (z[1] - l[4] * w[2]) * id[1];
      w[0] = (z[0] - l[1] * w[1] - l[3] * w[2]) * id[0];
    }
#pragma GCC unroll 16
    for (int r = 0; r < 6; ++r) {
#pragma GCC unroll 16
      for (int c = 0; c <= r; ++c) {
        schur[Lower(r, c)] += zr[r][0] * zr[c][0] + zr[r][1] * zr[c][1] + zr[r][2] * zr[c][2];
      }
    }
  }
  // The lane sums of the 21 entries, four at a time.
  const Pack zero_pack = Splat(0.0);
  double schur_sum[24];
#pragma GCC unroll 6
  for (int q = 0; q < 24; q += 4) {
    const Pack sums =
        lanes::Sum4(schur[q], q + 1 < 21 ? schur[q + 1] : zero_pack,
                    q + 2 < 21 ? schur[q + 2] : zero_pack, q + 3 < 21 ? schur[q + 3] : zero_pack);
    for (int i = 0; i < 4; ++i) schur_sum[q + i] = sums[i];
  }
#pragma GCC unroll 16
  for (int r = 0; r < 6; ++r) {
#pragma GCC unroll 16
    for (int c = 0; c <= r; ++c) {
      schur_(r, c) = schur_sum[Lower(r, c)];
      schur_(c, r) = schur_(r, c);
    }
  }
  schur_.diagonal() += row_mask_;
  if (!schur_llt_.Compute(schur_)) {
    schur_.diagonal().array() += 1e-14 * schur_.diagonal().maxCoeff();
    if (!schur_llt_.Compute(schur_)) return false;
  }
  return true;
}

WB_LANES_MULTIVERSION void SocpIpm::SolveReduced(bool correction, const Vector6d& by,
                                                 Vector6d* dy) {
  // [0 Aᵀ Gᵀ; A 0 0; G 0 −W²] [dx; dy; dz] = [bx; by; bz]:
  // dz = W⁻²(G dx − bz), H dx + Aᵀ dy = bx + Gᵀ W⁻² bz, (A H⁻¹ Aᵀ) dy = A H⁻¹ r̃ − by.
  // H dx = r is solved by eliminating each epigraph variable u (u = (r_u − H_zuᵀ z) / H_uu).
  // A correction has bz = 0 (see SolveKkt).
  const Pack zero = Splat(0.0);
  Pack rhs[6] = {zero, zero, zero, zero, zero, zero};
  Cones tmp;
  for (Lanes& ln : lanes_) {
    Vars& x = correction ? ln.cx : ln.dx;
    x = correction ? ln.ex : ln.bx;
    if (!correction) {
#pragma GCC unroll 16
      for (int k = 0; k < kSlots; ++k) {
        if (ln.any[k]) ApplyWInv2(ln.inv_beta[k], ln.wbar.c[k], ln.bz.c[k], tmp.c[k]);
      }
      AddConeTransposes(ln, tmp, &x);
    }
#pragma GCC unroll 16
    for (int q = 0; q < kVars; ++q) x.v[q] *= ln.keep[q];
#pragma GCC unroll 16
    for (int c = 0; c < 3; ++c) x.v[c] -= x.v[3] * ln.coupling[0][c] + x.v[4] * ln.coupling[1][c];
    Solve3(ln.l, ln.inv_d, x.v);
#pragma GCC unroll 16
    for (int r = 0; r < 6; ++r) {
      rhs[r] += RowTimes(ln.a, r, x.v);
    }
  }
  const Pack sums[2] = {lanes::Sum4(rhs[0], rhs[1], rhs[2], rhs[3]),
                        lanes::Sum4(rhs[4], rhs[5], zero, zero)};
  Vector6d total;
#pragma GCC unroll 16
  for (int r = 0; r < 6; ++r) total(r) = (sums[r / 4][r % 4] - by(r)) * (1.0 - row_mask_(r));
  *dy = schur_llt_.Solve(total);
  Pack dyp[6];
#pragma GCC unroll 16
  for (int r = 0; r < 6; ++r) dyp[r] = Splat((*dy)(r));
  for (Lanes& ln : lanes_) {
    Vars& x = correction ? ln.cx : ln.dx;
    Cones& dz = correction ? ln.cz : ln.dz;
    Cones& gx = correction ? ln.gcx : ln.gdx;
#pragma GCC unroll 16
    for (int c = 0; c < 3; ++c) {
      x.v[c] -= ColumnTimes(ln.a_hinv, c, dyp);
    }
#pragma GCC unroll 16
    for (int e = 0; e < 2; ++e) {
      x.v[3 + e] =
          x.v[3 + e] * ln.inv_h_uu[e] -
          (ln.coupling[e][0] * x.v[0] + ln.coupling[e][1] * x.v[1] + ln.coupling[e][2] * x.v[2]);
    }
    ConeProducts(ln, x, &gx);
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.any[k]) continue;
      Pack d[4];
#pragma GCC unroll 16
      for (int c = 0; c < 4; ++c) d[c] = correction ? gx.c[k][c] : gx.c[k][c] - ln.bz.c[k][c];
      ApplyWInv2(ln.inv_beta[k], ln.wbar.c[k], d, dz.c[k]);
    }
  }
}

WB_LANES_MULTIVERSION void SocpIpm::SolveKkt(const Vector6d& by, Vector6d* dy,
                                             int refinement_steps) {
  SolveReduced(false, by, dy);
  if (refinement_steps <= 0) return;
  const Pack zero = Splat(0.0);
  Pack acc = zero;
  Pack t[4];
  for (const Lanes& ln : lanes_) {
    for (const Pack& b : ln.bx.v) acc += b * b;
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.any[k]) continue;
      ApplyWInv(ln.inv_beta[k], ln.v.c[k], ln.bz.c[k], t);
      acc += Dot4(t, t);
    }
  }
  const double rhs2 = std::max(by.squaredNorm() + lanes::Sum(acc), 1e-300);
  double prev_e2 = 0.0;
  Cones neg_dz;
  for (int step = 0; step < refinement_steps; ++step) {
    // Residual of the dual and equality rows of the unreduced system. The z rows hold by
    // construction (dz = W⁻²(G dx − bz)); their computed residual bz − G dx + W² dz would be
    // the rounding of W² W⁻², which near the optimum (W² ill-conditioned) exceeds the error it
    // measures, and correcting for it only adds that noise. Their errors move the iterate
    // along the central path, not off the feasible set: ds is taken from the primal equation.
    Pack dyp[6], ey[6];
#pragma GCC unroll 16
    for (int r = 0; r < 6; ++r) {
      dyp[r] = Splat((*dy)(r));
      ey[r] = zero;
    }
    Pack e2p = zero;
    for (Lanes& ln : lanes_) {
      ln.ex = ln.bx;
#pragma GCC unroll 16
      for (int c = 0; c < 3; ++c) {
        ln.ex.v[c] -= ColumnTimes(ln.a, c, dyp);
      }
#pragma GCC unroll 16
      for (int r = 0; r < 6; ++r) {
        ey[r] += RowTimes(ln.a, r, ln.dx.v);
      }
#pragma GCC unroll 16
      for (int k = 0; k < kSlots; ++k) {
        if (!ln.any[k]) continue;
#pragma GCC unroll 16
        for (int c = 0; c < 4; ++c) neg_dz.c[k][c] = -ln.dz.c[k][c];
      }
      AddConeTransposes(ln, neg_dz, &ln.ex);
#pragma GCC unroll 16
      for (int q = 0; q < kVars; ++q) {
        const Pack e = ln.ex.v[q] * ln.keep[q];
        e2p += e * e;
      }
    }
    const Pack sums[2] = {lanes::Sum4(ey[0], ey[1], ey[2], ey[3]),
                          lanes::Sum4(ey[4], ey[5], e2p, zero)};
    Vector6d eyv;
#pragma GCC unroll 16
    for (int r = 0; r < 6; ++r) eyv(r) = by(r) - sums[r / 4][r % 4];
    const double e2 = eyv.cwiseProduct(Vector6d::Ones() - row_mask_).squaredNorm() + sums[1][2];
    // Stop when converged to round-off (relative residual 1e-13) or no longer contracting.
    if (e2 <= 1e-26 * rhs2 || (step > 0 && e2 > 0.25 * prev_e2)) break;
    prev_e2 = e2;
    Vector6d cy;
    SolveReduced(true, eyv, &cy);
    *dy += cy;
    for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
      for (int q = 0; q < kVars; ++q) ln.dx.v[q] += ln.cx.v[q];
#pragma GCC unroll 16
      for (int k = 0; k < kSlots; ++k) {
        if (!ln.any[k]) continue;
#pragma GCC unroll 16
        for (int c = 0; c < 4; ++c) {
          ln.dz.c[k][c] += ln.cz.c[k][c];
          ln.gdx.c[k][c] += ln.gcx.c[k][c];
        }
      }
    }
  }
}

WB_LANES_MULTIVERSION void SocpIpm::ColdStartPoint() {
  // Least-squares start of CVXOPT `coneqp` with W = I: the primal point minimises ‖s‖ subject
  // to G x + s = h, A x = b; the dual point minimises ‖z‖ subject to Gᵀz + Aᵀy + c = 0; both
  // are shifted into the cone interior along e. Absent cones sit at e.
  const Pack zero = Splat(0.0), one = Splat(1.0);
  SetIdentityScaling();
  Factor();  // H = GᵀG + masks is positive definite by construction.
  for (Lanes& ln : lanes_) {
    for (Pack& x : ln.bx.v) x = zero;
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.any[k]) continue;
#pragma GCC unroll 16
      for (int c = 0; c < 4; ++c) ln.bz.c[k][c] = ln.h_cone[k][c] * ln.present[k];
    }
  }
  Vector6d dy;
  SolveKkt(b_, &dy, 1);
  Pack shift_s = Splat(-1.0);
  for (Lanes& ln : lanes_) {
    ln.x0 = ln.dx;
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.any[k]) continue;
      // dz = 0 for an absent cone.
      Pack* s0 = ln.s0.c[k];
      s0[0] = (one - ln.present[k]) - ln.dz.c[k][0];
#pragma GCC unroll 16
      for (int c = 1; c < 4; ++c) s0[c] = -ln.dz.c[k][c];
      shift_s = lanes::Max(shift_s, ConeShift(s0));
    }
  }
  for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
    for (int q = 0; q < kVars; ++q) ln.bx.v[q] = q < 3 ? zero : -ln.cost_u[q - 3];
    for (auto& bz : ln.bz.c)
      for (Pack& x : bz) x = zero;
  }
  SolveKkt(Vector6d::Zero(), &y0_, 1);
  Pack shift_z = Splat(-1.0);
  for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.any[k]) continue;
      Pack* z0 = ln.z0.c[k];
      z0[0] = (one - ln.present[k]) + ln.dz.c[k][0];
#pragma GCC unroll 16
      for (int c = 1; c < 4; ++c) z0[c] = ln.dz.c[k][c];
      shift_z = lanes::Max(shift_z, ConeShift(z0));
    }
  }
  const double ss = lanes::Largest(shift_s), sz = lanes::Largest(shift_z);
  for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.any[k]) continue;
      if (ss >= 0.0) ln.s0.c[k][0] += (1.0 + ss) * ln.present[k];
      if (sz >= 0.0) ln.z0.c[k][0] += (1.0 + sz) * ln.present[k];
    }
  }
}

WB_LANES_MULTIVERSION void SocpIpm::Residuals(double* pres, double* dres, double* gap,
                                              double* pcost, double* dcost) {
  const Pack zero = Splat(0.0);
  Pack yp[6], ry[6];
#pragma GCC unroll 16
  for (int r = 0; r < 6; ++r) {
    yp[r] = Splat(y_(r));
    ry[r] = zero;
  }
  Pack rx2 = zero, rz2 = zero, gp = zero, pc = zero, hz = zero;
  Cones gx{};  // zeroed: ConeProducts writes only the present slots
  for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
    for (int c = 0; c < 3; ++c) {
      ln.r_x.v[c] = ColumnTimes(ln.a, c, yp);
    }
#pragma GCC unroll 16
    for (int e = 0; e < 2; ++e) {
      ln.r_x.v[3 + e] = ln.cost_u[e];
      pc += ln.cost_u[e] * ln.x.v[3 + e];
    }
#pragma GCC unroll 16
    for (int r = 0; r < 6; ++r) {
      ry[r] += RowTimes(ln.a, r, ln.x.v);
    }
    AddConeTransposes(ln, ln.z, &ln.r_x);
    ConeProducts(ln, ln.x, &gx);
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.any[k]) continue;
      Pack* rz = ln.r_z.c[k];
#pragma GCC unroll 16
      for (int c = 0; c < 4; ++c) {
        rz[c] = gx.c[k][c] + ln.s.c[k][c] - ln.h_cone[k][c];
        rz2 += rz[c] * rz[c];
      }
      gp += ln.present[k] * Dot4(ln.s.c[k], ln.z.c[k]);
      hz += ln.present[k] * Dot4(ln.h_cone[k], ln.z.c[k]);
    }
    for (const Pack& r : ln.r_x.v) rx2 += r * r;
  }
  const Pack sums[3] = {lanes::Sum4(ry[0], ry[1], ry[2], ry[3]), lanes::Sum4(ry[4], ry[5], gp, pc),
                        lanes::Sum4(hz, rz2, rx2, zero)};
#pragma GCC unroll 16
  for (int r = 0; r < 6; ++r) r_y_(r) = (sums[r / 4][r % 4] - b_(r)) * (1.0 - row_mask_(r));
  *gap = sums[1][2];
  *pcost = sums[1][3];
  *dcost = -b_.dot(y_) - sums[2][0];
  *pres = std::max(r_y_.norm(), std::sqrt(sums[2][1])) / h_norm_;
  *dres = std::sqrt(sums[2][2]) / c_norm_;
}

WB_LANES_MULTIVERSION double SocpIpm::SlackStepAndMaxStep(double cap) {
  Pack step = Splat(cap);
  for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
    for (int k = 0; k < kSlots; ++k) {
      if (!ln.any[k]) continue;
      // ds from the linearised primal equation G dx + ds = −r_z (rather than from the
      // complementarity row) so that solve errors never accumulate in the primal residual.
      Pack* ds = ln.ds.c[k];
#pragma GCC unroll 16
      for (int c = 0; c < 4; ++c) ds[c] = -ln.r_z.c[k][c] - ln.gdx.c[k][c];
      step = SocMaxStepLanes(ln.s.c[k], ln.s_jnorm2[k], ds, step);
      step = SocMaxStepLanes(ln.z.c[k], ln.z_jnorm2[k], ln.dz.c[k], step);
    }
  }
  return lanes::Smallest(step);
}

void SocpIpm::StartFromColdPoint() {
  y_ = y0_;
  for (Lanes& ln : lanes_) {
    ln.x = ln.x0;
    ln.s = ln.s0;
    ln.z = ln.z0;
  }
}

namespace {
// True when the dual residual `dres` after a step of length `step` from an iterate with dual
// residual `last_dres` exceeds twice the exact (1 − step) contraction of the linearised dual
// equation, by more than a tenth of the tolerance: the unrefined solves' rounding error then
// accumulates in the dual iterate. It does so long before the gap is small when the optimal
// multipliers are large, e.g. nearly parallel applied forces whose balls (19) are all active
// with nearly parallel normals (multipliers of order 1/angle between them), where an
// unrefined run loses its dual residual and has to be repeated from the start.
bool DualResidualDrifted(double last_dres, double step, double dres,
                         const SocpIpmSettings& settings) {
  return dres > 2.0 * (1.0 - step) * last_dres + 0.1 * settings.feasibility_tolerance;
}
}  // namespace

WB_LANES_MULTIVERSION SocpResult SocpIpm::Run(const SocpIpmSettings& settings, bool refine_always) {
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
      for (Lanes& ln : lanes_) {
        ln.x = ln.best_x;
        ln.s = ln.best_s;
        ln.z = ln.best_z;
      }
      best.iterations = res.iterations;
      best.status = SocpStatus::kOptimal;
      return best;
    }
    return res;
  };
  SocpResult res;
  // Refinement of the corrector solve: always with `refine_always`, from the first iteration
  // whose dual residual did not contract with the step (see DualResidualDrifted) and once the
  // gap is small.
  bool refine_all = refine_always;
  double last_dres = 0.0, last_step = 0.0;
  for (int it = 0;; ++it) {
    double pres, dres, gap, pcost, dcost;
    Residuals(&pres, &dres, &gap, &pcost, &dcost);
    if (it > 0 && DualResidualDrifted(last_dres, last_step, dres, settings)) refine_all = true;
    last_dres = dres;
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
      for (Lanes& ln : lanes_) {
        ln.best_x = ln.x;
        ln.best_s = ln.s;
        ln.best_z = ln.z;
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

    // Predictor (affine scaling): λ ∘ (W⁻¹ds + W dz) = −λ ∘ λ, i.e. W⁻¹ds + W dz = −λ.
    for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
      for (int q = 0; q < kVars; ++q) ln.bx.v[q] = -ln.r_x.v[q];
#pragma GCC unroll 16
      for (int k = 0; k < kSlots; ++k) {
        if (!ln.any[k]) continue;
        Pack w_lambda[4];
        ApplyW(ln.beta[k], ln.v.c[k], ln.lambda.c[k], w_lambda);
#pragma GCC unroll 16
        for (int c = 0; c < 4; ++c) {
          ln.bz.c[k][c] = (w_lambda[c] - ln.r_z.c[k][c]) * ln.present[k];
        }
      }
    }
    // The affine direction only sets the centring parameter: no refinement.
    Vector6d dy;
    SolveKkt(-r_y_, &dy, 0);
    const double alpha = SlackStepAndMaxStep(1.0);
    Pack gap_aff = Splat(0.0);
    for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
      for (int k = 0; k < kSlots; ++k) {
        if (!ln.any[k]) continue;
        Pack sa[4], za[4];
#pragma GCC unroll 16
        for (int c = 0; c < 4; ++c) {
          sa[c] = ln.s.c[k][c] + alpha * ln.ds.c[k][c];
          za[c] = ln.z.c[k][c] + alpha * ln.dz.c[k][c];
        }
        gap_aff += ln.present[k] * Dot4(sa, za);
        // W⁻¹ ds_a = −λ − W dz_a: the complementarity row of the affine system.
        ApplyW(ln.beta[k], ln.v.c[k], ln.dz.c[k], ln.dz_a.c[k]);
#pragma GCC unroll 16
        for (int c = 0; c < 4; ++c) ln.ds_a.c[k][c] = -ln.lambda.c[k][c] - ln.dz_a.c[k][c];
      }
    }
    const double ratio = std::clamp(lanes::Sum(gap_aff) / gap, 0.0, 1.0);
    const double sigma = ratio * ratio * ratio;  // Mehrotra's centring heuristic
    const Pack centre = Splat(sigma * mu);

    // Corrector: λ ∘ (W⁻¹ds + W dz) = −λ ∘ λ − (W⁻¹ds_a) ∘ (W dz_a) + σ μ e.
    for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
      for (int k = 0; k < kSlots; ++k) {
        if (!ln.any[k]) continue;
        // λ ⋄ (−λ ∘ λ) = −λ, so only the second-order and centring terms need the solve:
        // rs = λ ⋄ target − λ with target = σ μ e − ds_a ∘ dz_a.
        const Pack* da = ln.ds_a.c[k];
        const Pack* za = ln.dz_a.c[k];
        const Pack* lm = ln.lambda.c[k];
        Pack target[4];
        target[0] = centre - Dot4(da, za);
#pragma GCC unroll 16
        for (int c = 1; c < 4; ++c) target[c] = -(da[0] * za[c] + za[0] * da[c]);
        const Pack det = lm[0] * lm[0] - (lm[1] * lm[1] + lm[2] * lm[2] + lm[3] * lm[3]);
        Pack rs[4];
        const Pack u0 =
            (lm[0] * target[0] - (lm[1] * target[1] + lm[2] * target[2] + lm[3] * target[3])) / det;
        rs[0] = u0 - lm[0];
        const Pack inv_l0 = 1.0 / lm[0];  // one division for the three components
#pragma GCC unroll 16
        for (int c = 1; c < 4; ++c) rs[c] = (target[c] - u0 * lm[c]) * inv_l0 - lm[c];
        Pack w_rs[4];
        ApplyW(ln.beta[k], ln.v.c[k], rs, w_rs);
#pragma GCC unroll 16
        for (int c = 0; c < 4; ++c) {
          ln.bz.c[k][c] = (-ln.r_z.c[k][c] - w_rs[c]) * ln.present[k];
        }
      }
    }
    // Rounding error in the direction matters near the optimum, where the scaled KKT system
    // grows ill-conditioned, and wherever it has made the dual residual drift; elsewhere the
    // next iteration absorbs it.
    const bool refine = refine_all || res.duality_gap < 1e-6;
    SolveKkt(-r_y_, &dy, refine ? settings.refinement_steps : 0);
    double step = SlackStepAndMaxStep(1.0 / 0.99);
    step *= 0.99;
    if (!(step > 1e-14)) {
      res.status = SocpStatus::kNumericalError;
      return finish(res);
    }
    last_step = step;
    y_ += step * dy;
    for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
      for (int q = 0; q < kVars; ++q) ln.x.v[q] += step * ln.dx.v[q];
#pragma GCC unroll 16
      for (int k = 0; k < kSlots; ++k) {
        if (!ln.any[k]) continue;
#pragma GCC unroll 16
        for (int c = 0; c < 4; ++c) {
          ln.s.c[k][c] += step * ln.ds.c[k][c];
          ln.z.c[k][c] += step * ln.dz.c[k][c];
        }
      }
    }
  }
}

void SocpIpm::WriteSolution(const Positions& r, const Wrenches& h, bool trivial,
                            Wrenches* h_M) const {
  (void)r;
  for (Eigen::Index i = 0; i < n_; ++i) {
    const Effector& bl = effectors_[static_cast<size_t>(i)];
    if (trivial) {
      // The unique feasible point: h itself (its free parts are fixed by (18)).
      h_M->col(i) = h.col(i);
    } else {
      // The heads of block i (force) and block n + i (torque).
      const Eigen::Index qt = n_ + i;
      const Lanes& lf = lanes_[static_cast<size_t>(i / lanes::kWidth)];
      const Lanes& lt = lanes_[static_cast<size_t>(qt / lanes::kWidth)];
      const int l = static_cast<int>(i % lanes::kWidth);
      const int m = static_cast<int>(qt % lanes::kWidth);
      const Vector3d f(lf.x.v[0][l], lf.x.v[1][l], lf.x.v[2][l]);
      const Vector3d t(lt.x.v[0][m], lt.x.v[1][m], lt.x.v[2][m]);
      h_M->col(i).head<3>() = scale_ * (bl.off_f + bl.map[0] * f);
      h_M->col(i).tail<3>() = scale_ * (bl.off_t + bl.map[2] * t);
    }
  }
}

WB_LANES_MULTIVERSION SocpResult SocpIpm::Solve(const Positions& r, const Wrenches& h,
                                                const SocpIpmSettings& settings, bool warm,
                                                Wrenches* h_M) {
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
  PackLanes();

  bool use_warm = warm && have_previous_;
  if (use_warm) {
    for (const Effector& bl : effectors_) {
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
    // start's μ ≈ 1, so the run starts well centred close to the new optimum. The margins are
    // balanced per cone (below): a ball whose multiplier is large (z₀ ≫ 1, nearly parallel
    // applied forces) would otherwise restart at sᵀz ≈ τ z₀, far off the centre of the others.
    const double theta = settings.warm_blend;
    // The previous optimum sits on cone boundaries; the farther the data moved, the farther
    // the new optimum lies from it, and the deeper the start must be to stay centred.
    double change = 0.0;
    for (const Effector& bl : effectors_) change = std::max(change, (bl.h_in - bl.prev_h).norm());
    const double tau =
        std::max(settings.warm_margin, settings.warm_margin_per_change * change / scale_);
    const double rescale = prev_scale_ / scale_;
    y_ = untransform_ * prev_y_;
    if (theta > 0.0) y_ = (1.0 - theta) * y_ + theta * y0_;
    // The previous x violates this problem's equalities A x = b only by the change of b (and
    // of A); since the kept rows of A are orthonormal, x + Aᵀ(b − A x) satisfies them.
    const Pack zero = Splat(0.0);
    Pack ax[6] = {zero, zero, zero, zero, zero, zero};
    for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
      for (int q = 0; q < kVars; ++q) {
        ln.x.v[q] = rescale * ln.prev_x.v[q];
        if (theta > 0.0) ln.x.v[q] = (1.0 - theta) * ln.x.v[q] + theta * ln.x0.v[q];
      }
#pragma GCC unroll 16
      for (int rw = 0; rw < 6; ++rw) ax[rw] += RowTimes(ln.a, rw, ln.x.v);
    }
    Pack eq[6];
#pragma GCC unroll 16
    for (int rw = 0; rw < 6; ++rw)
      eq[rw] = Splat((b_(rw) - lanes::Sum(ax[rw])) * (1.0 - row_mask_(rw)));
    const Pack tau_p = Splat(tau);
    Cones gx{};  // zeroed: ConeProducts writes only the present slots
    for (Lanes& ln : lanes_) {
#pragma GCC unroll 16
      for (int c = 0; c < 3; ++c) ln.x.v[c] += ColumnTimes(ln.a, c, eq);
      ConeProducts(ln, ln.x, &gx);
#pragma GCC unroll 16
      for (int k = 0; k < kSlots; ++k) {
        if (!ln.any[k]) continue;
        Pack* s = ln.s.c[k];
        Pack* z = ln.z.c[k];
#pragma GCC unroll 16
        for (int c = 0; c < 4; ++c) {
          s[c] = ln.h_cone[k][c] - gx.c[k][c];
          z[c] = ln.prev_z.c[k][c];
          if (theta > 0.0) z[c] = (1.0 - theta) * z[c] + theta * ln.z0.c[k][c];
        }
        // Balanced margins: s moves τ / max(1, z₀) and z moves τ / max(1, s₀) into the cone,
        // so every pair restarts at sᵀz ≈ 2τ however large its multiplier.
        const Pack one = Splat(1.0);
        const Pack tau_s = tau_p / lanes::Max(one, z[0]);
        const Pack tau_z = tau_p / lanes::Max(one, s[0]);
        s[0] += ln.present[k] * lanes::Max(zero, tau_s + ConeShift(s));
        z[0] += ln.present[k] * lanes::Max(zero, tau_z + ConeShift(z));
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
    for (Lanes& ln : lanes_) {
      ln.prev_x = ln.x;
      ln.prev_s = ln.s;
      ln.prev_z = ln.z;
    }
    for (Effector& bl : effectors_) {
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
