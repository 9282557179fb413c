#pragma once
/// \file
/// One lock for every Ipopt call in the process. Debian's Ipopt 3.11 solves its linear systems
/// with the sequential MUMPS, whose Fortran code keeps global state: two solves at once (two
/// `bench run --jobs N` workers, two threads of a caller) corrupt each other and crash. Every
/// method that calls Ipopt holds this lock from creating or initialising an IpoptApplication to
/// the end of its last solve, and while destroying one (MUMPS frees its state then). Solves in
/// other threads wait: with several jobs, a time measured around an Ipopt-based solve includes
/// that wait.

#include <mutex>

namespace wb {

/// The process-wide Ipopt lock (one instance across all translation units: an inline function's
/// local static).
inline std::mutex& IpoptMutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace wb
