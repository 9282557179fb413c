#pragma once
/// \file
/// Canonical problems shared by the conformance suite and the per-method tests: the papers'
/// worked examples and seeded random grasps. Every random draw uses std::mt19937_64 with a
/// printed seed.

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "framework/core/problem.hpp"

namespace wb::testing {

/// A named problem.
struct NamedProblem {
  std::string name;
  Problem problem;
};

/// Builds a problem from per-effector positions, forces and torques.
Problem MakeProblem(const std::vector<Vector3d>& r, const std::vector<Vector3d>& f,
                    const std::vector<Vector3d>& t);

/// Donner2018 Fig. 2 1-D beam (effectors at x = ∓0.5 m): case (1) f = (2, 0), (2) f = (1, 1),
/// (3) f = (3, −1) N along x.
Problem DonnerFig2(double f1, double f2);

/// Erhart2015 Fig. 4: two effectors at x = ∓L, here with the applied wrench h given directly.
Problem ErhartFig4(double L, const Vector3d& f1, const Vector3d& t1, const Vector3d& f2,
                   const Vector3d& t2);

/// A random grasp with n effectors: positions uniform in a 1 m cube, forces ~ N(0, 10 N),
/// torques ~ N(0, 1 N m). With `centroid_at_com`, positions are shifted so Σ r_i = 0.
Problem RandomProblem(std::mt19937_64& rng, int n, bool centroid_at_com = false);

/// `count` planar two-effector problems from `seed`: positions uniform in [−1, 1]², forces
/// ~ N(0, 3 N) in x/y, torques about z ~ N(0, 1 N m) (the set of beam2d_benchmark).
std::vector<Problem> PlanarTwoEffectorProblems(std::uint64_t seed, int count);

/// Adds random positive-definite inertias, commanded accelerations and a twist.
void AddRandomDynamics(std::mt19937_64& rng, Problem* p);

/// The set every method is run on by the conformance suite (seed printed in the names).
std::vector<NamedProblem> ConformanceProblems(std::uint64_t seed);

/// A uniformly random rotation matrix.
Matrix3d RandomRotation(std::mt19937_64& rng);

/// The problem seen from a frame rotated by R (positions, wrenches, velocities rotate; inertias
/// become R J Rᵀ).
Problem Rotated(const Problem& p, const Matrix3d& R);

/// The problem with effectors relabelled: effector k of the result is `perm[k]` of `p`.
Problem Permuted(const Problem& p, const std::vector<int>& perm);

/// A random instance of mixed magnitudes for solver stress tests: forces of 0.01–100 N
/// (log-uniform norm, uniform direction), torques likewise in N m, positions in a 1 m cube, and
/// with probability 0.15 each a force or torque that is exactly zero, or (0.1 each) a single
/// zero component.
Problem RandomInstance(std::mt19937_64& rng, int n);

}  // namespace wb::testing
