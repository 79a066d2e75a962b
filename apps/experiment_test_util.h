// Helpers shared by the experiment tests (experiment_test.cc defines them).
#pragma once

#include <filesystem>
#include <string>

namespace swarmfuse::apps::test {

// The source tree: $SWARMFUSE_SOURCE_DIR (set by ctest), else the current directory.
std::filesystem::path SourceDir();

// The ConfigError message of parsing `yaml` as exp.yaml, or "" when it parses.
std::string ParseError(const std::string& yaml);

}  // namespace swarmfuse::apps::test
