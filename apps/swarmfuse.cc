// The swarmfuse command line: one program, one subcommand per job.
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <exception>

#include "apps/build_info.h"
#include "apps/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"swarmfuse: decentralized relative state estimation for aerial swarms"};
  app.set_version_flag("--version", swarmfuse::apps::VersionLine(),
                       "Print the version and the git commit of this build, then exit");
  app.require_subcommand(1);
  int exit_code = 0;
  swarmfuse::apps::AddVersionCommand(app, exit_code);
  swarmfuse::apps::AddCheckCommand(app, exit_code);
  swarmfuse::apps::AddSimulateCommand(app, exit_code);
  swarmfuse::apps::AddRunCommand(app, exit_code);
  swarmfuse::apps::AddConfigCommand(app, exit_code);
  swarmfuse::apps::AddEvalCommand(app, exit_code);
  swarmfuse::apps::AddDemoCommand(app, exit_code);
  swarmfuse::apps::AddResultsCommand(app, exit_code);
  swarmfuse::apps::AddImportCommand(app, exit_code);
  swarmfuse::apps::AddExperimentCommand(app, exit_code);
  swarmfuse::apps::AddNodeCommand(app, exit_code);
  swarmfuse::apps::AddSwarmCommand(app, exit_code);
  swarmfuse::apps::AddExportCommand(app, exit_code);
  swarmfuse::apps::AddRenderCommand(app, exit_code);
  swarmfuse::apps::AddDetectCommand(app, exit_code);
  swarmfuse::apps::AddFrontendEvalCommand(app, exit_code);
  swarmfuse::apps::AddOracleRangesCommand(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 1;
  }
  return exit_code;
}
