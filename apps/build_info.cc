#include "apps/build_info.h"

#include <fmt/core.h>

#include "build_commit.h"  // generated: SWARMFUSE_GIT_COMMIT, SWARMFUSE_GIT_DIRTY
#include "core/version.h"

namespace swarmfuse::apps {

const BuildInfo& GetBuildInfo() {
  static const BuildInfo info{kVersion, SWARMFUSE_GIT_COMMIT, SWARMFUSE_GIT_DIRTY,
                              SWARMFUSE_BUILD_TYPE};
  return info;
}

std::string VersionLine() {
  const BuildInfo& b = GetBuildInfo();
  return fmt::format("swarmfuse {} (git {}{}, {})", b.version, b.git_commit,
                     b.git_dirty ? ", modified tracked files" : "", b.build_type);
}

}  // namespace swarmfuse::apps
