#include "framework/runner/build_info.hpp"

#include <unistd.h>

#include "build_info_generated.hpp"

namespace wb {

BuildInfo CurrentBuildInfo() {
  BuildInfo info;
  info.version = WB_BUILD_VERSION;
  info.git_commit = WB_BUILD_GIT_COMMIT;
  info.git_dirty = WB_BUILD_GIT_DIRTY != 0;
  info.compiler = WB_BUILD_COMPILER;
  info.build_type = WB_BUILD_TYPE;
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) == 0) info.host = host;
  return info;
}

}  // namespace wb
