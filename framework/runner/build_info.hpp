#pragma once
/// \file
/// What the binary was built from, for the reproducibility record.

#include <string>

namespace wb {

/// Build facts, fixed at build time except the host.
struct BuildInfo {
  std::string version;     ///< project version
  std::string git_commit;  ///< commit of the source tree at build time, or "unknown"
  bool git_dirty = false;  ///< tracked files differed from the commit at build time
  std::string compiler;    ///< compiler id and version
  std::string build_type;  ///< CMAKE_BUILD_TYPE
  std::string host;        ///< host name at run time

  /// The code version in every resume key: "<version>+<commit>[-dirty]".
  std::string code_version() const {
    return version + "+" + git_commit + (git_dirty ? "-dirty" : "");
  }
};

/// The build facts of this binary.
BuildInfo CurrentBuildInfo();

}  // namespace wb
