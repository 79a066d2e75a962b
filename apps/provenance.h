// provenance.json: what made a results directory, so that a number in a
// paper can be traced to a build, a command and its inputs (docs/eval.md
// "Provenance"). Written by run, demo, experiment and swarm beside their
// results; metrics.json and runs.csv point to it.
#ifndef SWARMFUSE_APPS_PROVENANCE_H_
#define SWARMFUSE_APPS_PROVENANCE_H_

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/swarm_log.h"

namespace swarmfuse::apps {

inline constexpr const char* kProvenanceFile = "provenance.json";

// What produced one results directory.
struct ProvenanceInputs {
  std::string command;                // the subcommand, e.g. "run"
  std::filesystem::path log_dir;      // the log replayed (empty: none)
  const LogMeta* log_meta = nullptr;  // its meta.yaml, as read
  std::string method;                 // RunConfig::method
  std::string preset;                 // the starting preset, e.g. "proposed"
  std::filesystem::path config_path;  // --config (empty: the preset alone)
  // Every option's value as run, as a YAML run config (apps/options_table.h
  // OptionsYaml): what the preset and the config file came to. Empty: none.
  std::string effective_options;
};

// Lowercase hex SHA-256 of `data`, and of a file's bytes (throws
// std::runtime_error naming the file when it cannot be read).
std::string Sha256Hex(const std::string& data);
std::string FileSha256Hex(const std::filesystem::path& path);

// SHA-256 of every regular file under `dir`, by path relative to it.
nlohmann::json DirectoryHashes(const std::filesystem::path& dir);

// This process's command line (Linux /proc/self/cmdline), argv[0] first.
std::vector<std::string> CommandLine();

// version, git commit and dirty flag, build type, command line, working
// directory, method, preset, the config file (path, SHA-256, text), the
// effective options (YAML text), the log (path, meta.yaml provenance,
// SHA-256 of each file).
nlohmann::json ProvenanceJson(const ProvenanceInputs& in);

// Writes ProvenanceJson(in) to dir/provenance.json (atomically).
void WriteProvenance(const std::filesystem::path& dir, const ProvenanceInputs& in);

// "--out" policy of the commands that write results: true when `dir` is
// absent or an empty directory. Otherwise, without `force`, prints why on
// stderr and returns false.
bool OutputDirUsable(const std::filesystem::path& dir, bool force);

}  // namespace swarmfuse::apps

#endif  // SWARMFUSE_APPS_PROVENANCE_H_
