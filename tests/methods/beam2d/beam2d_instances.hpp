#pragma once
/// \file
/// Seeded random planar two-effector problems for the beam2d cross-check and benchmark.

#include <cstdint>
#include <vector>

#include "framework/core/problem.hpp"

namespace wb::testing {

/// `count` planar problems (r_i in the x/y-plane, forces in x/y, torques about z) from `seed`,
/// drawn from several families so that every case of beam2d.hpp occurs: general positions,
/// beams along x (CoM off-centre), one or both torques zero, same-sign large torques, forces
/// that oppose each other, and small forces against large torques.
std::vector<Problem> RandomPlanarProblems(std::uint64_t seed, int count);

}  // namespace wb::testing
