#pragma once
/// \file
/// A heap-allocation counter for "no heap use in Decompose" checks (ARCHITECTURE.md "Tests").
/// It counts at the C allocator, so Eigen's std::malloc is seen as well as operator new, in
/// Release and sanitizer builds alike: linking this file interposes malloc and its siblings (or,
/// under AddressSanitizer, installs the sanitizer's allocation hook) in the test binary.

#include <cstddef>

namespace wb::testing {

/// Number of heap allocations (malloc, calloc, realloc, aligned allocations, operator new)
/// since program start.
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
