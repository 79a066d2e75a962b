// DDS tests on one machine must not hear each other (ctest -j, several
// worktrees): each gets a discovery tag of its own (DdsOptions::tag).
#ifndef SWARMFUSE_TESTS_TESTING_DDS_ISOLATION_H_
#define SWARMFUSE_TESTS_TESTING_DDS_ISOLATION_H_

#include <unistd.h>

#include <chrono>
#include <string>

namespace swarmfuse::testing {

inline std::string UniqueDdsTag(const std::string& test) {
  const auto ns = std::chrono::steady_clock::now().time_since_epoch().count();
  return "test-" + test + "-" + std::to_string(getpid()) + "-" + std::to_string(ns);
}

}  // namespace swarmfuse::testing

#endif  // SWARMFUSE_TESTS_TESTING_DDS_ISOLATION_H_
