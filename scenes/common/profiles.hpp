#pragma once
/// \file
/// Smooth scalar profiles for desired trajectories (value, first and second derivative, and
/// the integral), so controllers get consistent position, velocity and acceleration.

namespace wb {

/// A value with its time derivatives and time integral.
struct Profile {
  double value = 0.0;     ///< y(t)
  double rate = 0.0;      ///< ẏ(t)
  double accel = 0.0;     ///< ÿ(t)
  double integral = 0.0;  ///< ∫_0^t y dτ
};

/// Quintic smooth step from 0 (t ≤ t0) to `height` (t ≥ t0 + T): y = height σ(u),
/// σ(u) = 10u³ − 15u⁴ + 6u⁵, u = (t − t0)/T (minimum jerk). T must be > 0.
Profile SmoothStep(double t, double t0, double T, double height);

/// Sum of two profiles (componentwise).
Profile operator+(const Profile& a, const Profile& b);
/// Difference of two profiles (componentwise).
Profile operator-(const Profile& a, const Profile& b);

}  // namespace wb
