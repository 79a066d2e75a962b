// Each subcommand of the swarmfuse program lives in its own cmd_*.cc file and
// registers itself on the CLI11 app here. A command's callback returns the
// process exit code through `exit_code`.
#ifndef SWARMFUSE_APPS_COMMANDS_H_
#define SWARMFUSE_APPS_COMMANDS_H_

#include <CLI/CLI.hpp>
#include <optional>

namespace swarmfuse::apps {

void AddVersionCommand(CLI::App& app, int& exit_code);
void AddCheckCommand(CLI::App& app, int& exit_code);
void AddSimulateCommand(CLI::App& app, int& exit_code);
void AddRunCommand(CLI::App& app, int& exit_code);
void AddEvalCommand(CLI::App& app, int& exit_code);
void AddDemoCommand(CLI::App& app, int& exit_code);
void AddResultsCommand(CLI::App& app, int& exit_code);
void AddImportCommand(CLI::App& app, int& exit_code);
void AddExperimentCommand(CLI::App& app, int& exit_code);
void AddNodeCommand(CLI::App& app, int& exit_code);
void AddSwarmCommand(CLI::App& app, int& exit_code);

struct RunConfig;
// The link flags of `node` and `swarm` (cmd_node.cc): overrides of the run
// configuration's comm section.
struct LinkFlags {
  std::optional<double> loss, latency_ms, jitter_ms;
};
void AddLinkOptions(CLI::App* cmd, LinkFlags* flags);
void ApplyLinkFlags(const LinkFlags& flags, RunConfig* config);

}  // namespace swarmfuse::apps

#endif  // SWARMFUSE_APPS_COMMANDS_H_
