#pragma once
/// \file
/// A counting global operator new for "no heap use in Decompose" checks (ARCHITECTURE.md
/// "Tests"). Linking this file replaces operator new/delete in the test binary.

#include <cstddef>

namespace wb::testing {

/// Number of operator-new calls since program start.
std::size_t AllocationCount();

/// Counts allocations made while alive.
class AllocationScope {
 public:
  /// Starts counting.
  AllocationScope() : start_(AllocationCount()) {}
  /// Allocations since construction.
  std::size_t count() const { return AllocationCount() - start_; }

 private:
  std::size_t start_;
};

}  // namespace wb::testing
