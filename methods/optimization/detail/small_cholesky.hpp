#pragma once
/// \file
/// Cholesky factorisation of a small fixed-size symmetric positive definite matrix, fully
/// unrolled at compile time. The interior-point solver factors two 3 × 3 matrices per effector
/// and one 6 × 6 matrix per iteration and solves with matrix right-hand sides; Eigen's `LLT`
/// routes matrix right-hand sides through its general blocked triangular solver, which costs
/// more than the arithmetic at these sizes.

#include <Eigen/Core>
#include <cmath>

namespace wb {

/// A = L Lᵀ for a fixed-size N × N matrix (lower triangle of the argument read).
template <int N>
class SmallCholesky {
 public:
  using Matrix = Eigen::Matrix<double, N, N>;
  using Vector = Eigen::Matrix<double, N, 1>;

  /// Factors `a`; returns false when a pivot is not positive and finite (A not numerically
  /// positive definite). Does not allocate.
  bool Compute(const Matrix& a) {
    // Left-looking. The last term of pivot d_j, L_{j,j−1}², is taken as s² / d_{j−1}, with s the
    // entry of column j − 1 before its division by L_{j−1,j−1}: a pivot then waits on the
    // previous one through a multiply-add and a division only, and the square root
    // 1 / L_jj = √(1 / d_j) is off that chain. (At n = 2 the ipm's iteration is bound by such
    // chains, not by its arithmetic.)
    double rd_prev = 0.0;
    // s(i): entry i of the last column before its division by the pivot (only entry j of
    // column j − 1 is read, before column j overwrites the entries below it).
    Vector s = Vector::Zero();
#pragma GCC unroll 8
    for (int j = 0; j < N; ++j) {
      double d = a(j, j);
#pragma GCC unroll 8
      for (int k = 0; k + 1 < j; ++k) d -= l_(j, k) * l_(j, k);
      if (j > 0) d -= s(j) * s(j) * rd_prev;
      if (!(d > 0.0) || !std::isfinite(d)) return false;
      const double rd = 1.0 / d;
      const double inv = std::sqrt(rd);
      inv_diag_(j) = inv;
      l_(j, j) = d * inv;
#pragma GCC unroll 8
      for (int i = j + 1; i < N; ++i) {
        double si = a(i, j);
#pragma GCC unroll 8
        for (int k = 0; k < j; ++k) si -= l_(i, k) * l_(j, k);
        s(i) = si;
        l_(i, j) = si * inv;
      }
      rd_prev = rd;
    }
    return true;
  }

  /// Solves L y = b in place (forward substitution) for every column of `x` (N × m).
  template <typename Derived>
  void ForwardInPlace(Eigen::MatrixBase<Derived>& x) const {
    for (Eigen::Index c = 0; c < x.cols(); ++c) {
#pragma GCC unroll 8
      for (int i = 0; i < N; ++i) {
        double s = x(i, c);
#pragma GCC unroll 8
        for (int k = 0; k < i; ++k) s -= l_(i, k) * x(k, c);
        x(i, c) = s * inv_diag_(i);
      }
    }
  }

  /// Solves Lᵀ y = b in place (back substitution) for every column of `x` (N × m).
  template <typename Derived>
  void BackwardInPlace(Eigen::MatrixBase<Derived>& x) const {
    // Column by column of Lᵀ from the last: each unknown, once known, is taken out of every
    // earlier row at once, so the chain from one unknown to the next is one multiply-add
    // (summing each row's terms in order would put a row's whole sum on it).
    for (Eigen::Index c = 0; c < x.cols(); ++c) {
#pragma GCC unroll 8
      for (int i = N - 1; i >= 0; --i) {
        x(i, c) *= inv_diag_(i);
#pragma GCC unroll 8
        for (int r = 0; r < i; ++r) x(r, c) -= l_(i, r) * x(i, c);
      }
    }
  }

  /// Replaces the rows of `z` (m × N) by the solution of Z Lᵀ = B (Z = B L⁻ᵀ), one column
  /// operation at a time (contiguous for column-major `z`).
  template <typename Derived>
  void RightForwardInPlace(Eigen::MatrixBase<Derived>& z) const {
#pragma GCC unroll 8
    for (int j = 0; j < N; ++j) {
#pragma GCC unroll 8
      for (int k = 0; k < j; ++k) z.col(j) -= l_(j, k) * z.col(k);
      z.col(j) *= inv_diag_(j);
    }
  }

  /// Replaces the rows of `z` (m × N) by the solution of W L = Z (W = Z L⁻¹).
  template <typename Derived>
  void RightBackwardInPlace(Eigen::MatrixBase<Derived>& z) const {
#pragma GCC unroll 8
    for (int j = N - 1; j >= 0; --j) {
#pragma GCC unroll 8
      for (int k = j + 1; k < N; ++k) z.col(j) -= l_(k, j) * z.col(k);
      z.col(j) *= inv_diag_(j);
    }
  }

  /// Solves A x = b in place for every column of `x` (N × m).
  template <typename Derived>
  void SolveInPlace(Eigen::MatrixBase<Derived>& x) const {
    ForwardInPlace(x);
    BackwardInPlace(x);
  }

  /// Returns the factor L (zero above the diagonal).
  Matrix MatrixL() const { return l_.template triangularView<Eigen::Lower>(); }

  /// Returns A⁻¹ b for a vector b.
  Vector Solve(const Vector& b) const {
    Vector x = b;
    SolveInPlace(x);
    return x;
  }

 private:
  Matrix l_ = Matrix::Zero();
  Vector inv_diag_ = Vector::Zero();
};

}  // namespace wb
