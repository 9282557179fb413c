#pragma once
/// \file
/// The skew-symmetric cross-product matrix S(a), S(a) b = a × b [Donner2018 eq. 2].

#include "framework/core/types.hpp"

namespace wb {

/// Returns S(a) such that S(a) b = a × b [Donner2018 eq. 2].
inline Matrix3d Skew(const Vector3d& a) {
  Matrix3d s;
  s << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return s;
}

}  // namespace wb
