// The valid log every log fuzz target starts from: two drones flying 2 s,
// with every stream and most optional fields. Its files are also the seeds
// of tests/fuzz/corpus/log_*.
#ifndef SWARMFUSE_TESTS_FUZZ_LOG_TEMPLATE_H_
#define SWARMFUSE_TESTS_FUZZ_LOG_TEMPLATE_H_

#include <filesystem>
#include <string>

#include "core/swarm_log.h"

namespace swarmfuse::fuzz {

SwarmLog TemplateLog();
// Writes the template's files into `dir`.
void WriteTemplateLog(const std::filesystem::path& dir);
// Rewrites one file of the template in `dir` (e.g. "vio.csv").
void WriteTemplateFile(const std::filesystem::path& dir, const std::string& file);

}  // namespace swarmfuse::fuzz

#endif  // SWARMFUSE_TESTS_FUZZ_LOG_TEMPLATE_H_
