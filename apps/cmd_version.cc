#include <fmt/core.h>

#include "apps/build_info.h"
#include "apps/commands.h"

namespace swarmfuse::apps {

void AddVersionCommand(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "version", "Print the version and the git commit of this build (as --version)");
  cmd->callback([&exit_code]() {
    fmt::print("{}\n", VersionLine());
    exit_code = 0;
  });
}

}  // namespace swarmfuse::apps
