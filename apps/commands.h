// Each subcommand of the swarmfuse program lives in its own cmd_*.cc file and
// registers itself on the CLI11 app here. A command's callback returns the
// process exit code through `exit_code`.
#ifndef SWARMFUSE_APPS_COMMANDS_H_
#define SWARMFUSE_APPS_COMMANDS_H_

#include <CLI/CLI.hpp>

namespace swarmfuse::apps {

void AddVersionCommand(CLI::App& app, int& exit_code);
void AddCheckCommand(CLI::App& app, int& exit_code);
void AddSimulateCommand(CLI::App& app, int& exit_code);
void AddRunCommand(CLI::App& app, int& exit_code);
void AddConfigCommand(CLI::App& app, int& exit_code);
void AddEvalCommand(CLI::App& app, int& exit_code);
void AddDemoCommand(CLI::App& app, int& exit_code);
void AddResultsCommand(CLI::App& app, int& exit_code);
void AddImportCommand(CLI::App& app, int& exit_code);
void AddExperimentCommand(CLI::App& app, int& exit_code);
void AddNodeCommand(CLI::App& app, int& exit_code);
void AddSwarmCommand(CLI::App& app, int& exit_code);
void AddExportCommand(CLI::App& app, int& exit_code);
// The visual frontend (docs/frontend.md): cmd_render.cc, cmd_detect.cc, cmd_frontend_eval.cc.
void AddRenderCommand(CLI::App& app, int& exit_code);
void AddDetectCommand(CLI::App& app, int& exit_code);
void AddFrontendEvalCommand(CLI::App& app, int& exit_code);
void AddOracleRangesCommand(CLI::App& app, int& exit_code);

// The link flags of `node` and `swarm` (apps/node.h), defined in cmd_node.cc.
struct LinkFlags;
void AddLinkOptions(CLI::App* cmd, LinkFlags* flags);

}  // namespace swarmfuse::apps

#endif  // SWARMFUSE_APPS_COMMANDS_H_
