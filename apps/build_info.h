// What this binary is: the version and the git commit it was built from
// (read by cmake/GitCommit.cmake at build time). `swarmfuse --version` prints
// it; every results directory records it in provenance.json.
#ifndef SWARMFUSE_APPS_BUILD_INFO_H_
#define SWARMFUSE_APPS_BUILD_INFO_H_

#include <string>

namespace swarmfuse::apps {

struct BuildInfo {
  std::string version;     // the project's version (CMake's PROJECT_VERSION)
  std::string git_commit;  // full hash, or "unknown" outside a git checkout
  bool git_dirty = false;  // tracked files differed from the commit at build time
  std::string build_type;  // CMAKE_BUILD_TYPE
};

const BuildInfo& GetBuildInfo();

// "swarmfuse 0.1.0 (git 0123abc…, modified tracked files, Release)".
std::string VersionLine();

}  // namespace swarmfuse::apps

#endif  // SWARMFUSE_APPS_BUILD_INFO_H_
