/// \file
/// The fixed-step grid checks (see fixed_step.hpp).

#include "scenes/common/fixed_step.hpp"

namespace wb {

bool IsPositiveMultiple(double period, double dt) {
  const double ratio = period / dt;
  return !(std::abs(ratio - std::round(ratio)) > 1e-9 * ratio || ratio < 0.5);
}

}  // namespace wb
