#include "tests/methods/beam2d/beam2d_instances.hpp"

#include <random>

namespace wb::testing {

std::vector<Problem> RandomPlanarProblems(std::uint64_t seed, int count) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::vector<Problem> out;
  out.reserve(static_cast<size_t>(count));
  for (int k = 0; k < count; ++k) {
    const int family = k % 6;
    Problem p;
    p.Resize(2);
    if (family == 1 || family == 4) {  // beam along x, CoM anywhere between the ends
      const double l = 0.5 + 2.0 * std::abs(uni(rng));
      const double c = 0.4 * l * uni(rng);
      p.r(0, 0) = -0.5 * l + c;
      p.r(0, 1) = 0.5 * l + c;
    } else {
      for (int i = 0; i < 2; ++i) {
        p.r(0, i) = uni(rng);
        p.r(1, i) = uni(rng);
      }
    }
    for (int i = 0; i < 2; ++i) {
      p.h(0, i) = 3.0 * unit(rng);
      p.h(1, i) = 3.0 * unit(rng);
      p.h(5, i) = unit(rng);
    }
    switch (family) {
      case 2:  // one torque zero, sometimes both
        p.h(5, 0) = 0.0;
        if (k % 12 == 2) p.h(5, 1) = 0.0;
        break;
      case 3: {  // same-sign, large torques
        const double sign = uni(rng) > 0 ? 1.0 : -1.0;
        p.h(5, 0) = sign * 3.0 * std::abs(unit(rng));
        p.h(5, 1) = sign * 3.0 * std::abs(unit(rng));
        break;
      }
      case 4:  // opposing forces (squeeze or pull) on the beam
        p.h.col(1).head<2>() = -p.h.col(0).head<2>() + 0.5 * Eigen::Vector2d(unit(rng), unit(rng));
        break;
      case 5:  // small forces, larger torques
        p.h.topRows<2>() *= 0.2;
        p.h.row(5) *= 2.0;
        break;
      default:
        break;
    }
    out.push_back(p);
  }
  return out;
}

}  // namespace wb::testing
