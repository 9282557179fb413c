/// \file
/// Smooth profiles (see profiles.hpp).

#include "scenes/common/profiles.hpp"

namespace wb {

Profile SmoothStep(double t, double t0, double T, double height) {
  Profile p;
  if (t <= t0) return p;
  const double u = (t - t0) / T;
  if (u >= 1.0) {
    p.value = height;
    // ∫_0^1 σ du = 1/2.
    p.integral = height * T * (0.5 + (u - 1.0));
    return p;
  }
  const double u2 = u * u, u3 = u2 * u, u4 = u3 * u, u5 = u4 * u, u6 = u5 * u;
  p.value = height * (10 * u3 - 15 * u4 + 6 * u5);
  p.rate = height * (30 * u2 - 60 * u3 + 30 * u4) / T;
  p.accel = height * (60 * u - 180 * u2 + 120 * u3) / (T * T);
  p.integral = height * T * (2.5 * u4 - 3 * u5 + u6);
  return p;
}

Profile operator+(const Profile& a, const Profile& b) {
  return {a.value + b.value, a.rate + b.rate, a.accel + b.accel, a.integral + b.integral};
}

Profile operator-(const Profile& a, const Profile& b) {
  return {a.value - b.value, a.rate - b.rate, a.accel - b.accel, a.integral - b.integral};
}

}  // namespace wb
