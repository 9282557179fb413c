/// \file
/// SmallCholesky, the unrolled factor and solves of the ipm's 6 × 6 Schur system and its setup:
/// the factor reproduces the matrix, the solves are backward stable on matrices up to the
/// condition numbers the ipm meets near an optimum, matrix right-hand sides solve column by
/// column, and a matrix that is not positive definite is refused.
#include "methods/optimization/detail/small_cholesky.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>

namespace wb {
namespace {

using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

constexpr double kEps = std::numeric_limits<double>::epsilon();

// A random symmetric positive definite matrix Q diag(λ) Qᵀ whose eigenvalues λ are spread
// log-uniformly over [1, condition], times `scale`.
Matrix6 RandomSpd(std::mt19937_64& rng, double condition, double scale) {
  std::normal_distribution<double> normal;
  Matrix6 g;
  for (int i = 0; i < 36; ++i) g(i) = normal(rng);
  const Eigen::HouseholderQR<Matrix6> qr(g);
  const Matrix6 q = qr.householderQ();
  Vector6 lambda;
  for (int i = 0; i < 6; ++i) lambda(i) = scale * std::pow(condition, i / 5.0);
  return q * lambda.asDiagonal() * q.transpose();
}

TEST(SmallCholesky, FactorReproducesTheMatrix) {
  std::mt19937_64 rng(11);
  for (const double condition : {1e0, 1e4, 1e8, 1e12}) {
    for (int trial = 0; trial < 50; ++trial) {
      const Matrix6 a = RandomSpd(rng, condition, 1e-3);
      SmallCholesky<6> chol;
      ASSERT_TRUE(chol.Compute(a)) << "condition " << condition;
      const Matrix6 l = chol.MatrixL();
      // Cholesky's backward error is at most about N u |L| |Lᵀ| entrywise (Higham, Accuracy
      // and Stability of Numerical Algorithms, Thm. 10.3); 4 N u of the largest entry of
      // |L| |Lᵀ| leaves a factor of 4 for the rounding of the product formed here.
      const double bound = 4 * 6 * kEps * (l.cwiseAbs() * l.cwiseAbs().transpose()).maxCoeff();
      EXPECT_LE((l * l.transpose() - a).cwiseAbs().maxCoeff(), bound)
          << "condition " << condition << ", trial " << trial;
      EXPECT_TRUE((l.diagonal().array() > 0.0).all());
    }
  }
}

TEST(SmallCholesky, SolveIsBackwardStable) {
  // ‖A x − b‖ ≤ c u ‖A‖ ‖x‖ whatever the condition number: the property of a Cholesky solve
  // (Higham Thm. 10.4) that the ipm's refinement relies on. c = 4 N².
  std::mt19937_64 rng(12);
  std::normal_distribution<double> normal;
  for (const double condition : {1e0, 1e4, 1e8, 1e12}) {
    for (int trial = 0; trial < 50; ++trial) {
      const Matrix6 a = RandomSpd(rng, condition, 1e2);
      Vector6 b;
      for (int i = 0; i < 6; ++i) b(i) = normal(rng);
      SmallCholesky<6> chol;
      ASSERT_TRUE(chol.Compute(a));
      const Vector6 x = chol.Solve(b);
      const double bound = 4 * 36 * kEps * a.norm() * x.norm();
      EXPECT_LE((a * x - b).norm(), bound) << "condition " << condition << ", trial " << trial;
      // And it agrees with Eigen's LLT to the condition number times the rounding.
      const Vector6 reference = a.llt().solve(b);
      EXPECT_LE((x - reference).norm(), 4 * 36 * kEps * condition * reference.norm())
          << "condition " << condition << ", trial " << trial;
    }
  }
}

TEST(SmallCholesky, MatrixRightHandSidesSolveColumnByColumn) {
  std::mt19937_64 rng(13);
  std::normal_distribution<double> normal;
  const Matrix6 a = RandomSpd(rng, 1e6, 1.0);
  Eigen::Matrix<double, 6, 3> b;
  for (int i = 0; i < 18; ++i) b(i) = normal(rng);
  SmallCholesky<6> chol;
  ASSERT_TRUE(chol.Compute(a));
  Eigen::Matrix<double, 6, 3> x = b;
  chol.SolveInPlace(x);
  for (int c = 0; c < 3; ++c) {
    // The same operations in the same order on each column: bit-identical.
    EXPECT_EQ(x.col(c), chol.Solve(b.col(c))) << "column " << c;
  }
}

TEST(SmallCholesky, RefusesMatricesThatAreNotPositiveDefinite) {
  std::mt19937_64 rng(14);
  Matrix6 a = RandomSpd(rng, 1e3, 1.0);
  SmallCholesky<6> chol;
  ASSERT_TRUE(chol.Compute(a));
  // A negative eigenvalue: A − 2 λ_min(A) v vᵀ for the eigenvector v of the smallest eigenvalue.
  const Eigen::SelfAdjointEigenSolver<Matrix6> eig(a);
  const Vector6 v = eig.eigenvectors().col(0);
  EXPECT_FALSE(chol.Compute(a - 2.0 * eig.eigenvalues()(0) * v * v.transpose()));
  // A zero pivot, at the last column. (A numerically singular matrix, e.g. with two equal
  // rows, may leave a pivot of rounding size and be factored: only an exact zero is refused.)
  Matrix6 singular = a;
  singular.row(5).setZero();
  singular.col(5).setZero();
  EXPECT_FALSE(chol.Compute(singular));
  // A NaN or an infinity.
  Matrix6 nan = a;
  nan(3, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(chol.Compute(nan));
  Matrix6 inf = a;
  inf(0, 0) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(chol.Compute(inf));
}

}  // namespace
}  // namespace wb
