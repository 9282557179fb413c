#pragma once
/// \file
/// Counts the program's heap allocations at the C allocator (malloc and its siblings, which
/// operator new and Eigen both reach), so that a control loop can check it allocates nothing.
/// Linking allocation_count.cpp interposes malloc, calloc, realloc and the aligned allocators
/// for the whole program (glibc), or installs AddressSanitizer's allocation hook under ASan.

#include <cstddef>

/// Heap allocations since program start.
std::size_t HeapAllocations();
