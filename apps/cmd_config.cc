#include <fmt/core.h>

#include "apps/commands.h"
#include "apps/options_table.h"
#include "apps/run_config.h"

namespace swarmfuse::apps {

void AddConfigCommand(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "config", "Print the effective run options as YAML, or the options reference (Markdown)");
  auto config_path = std::make_shared<std::string>();
  auto preset = std::make_shared<std::string>("proposed");
  auto markdown = std::make_shared<bool>(false);
  cmd->add_option("--preset", *preset,
                  "Starting configuration: proposed, paper, no_uwb, no_detection, vio_only, ekf")
      ->capture_default_str();
  cmd->add_option("--config", *config_path, "Run configuration YAML applied over the preset");
  cmd->add_flag("--markdown", *markdown,
                "Print docs/estimator-config.md (generated from the options table) instead");
  cmd->callback([=, &exit_code]() {
    if (*markdown) {
      fmt::print("{}", OptionsMarkdown());
      exit_code = 0;
      return;
    }
    RunConfig config = PresetConfig(*preset);
    if (!config_path->empty()) config = LoadRunConfig(*config_path, config);
    ValidateOptions(config);
    fmt::print("# swarmfuse config --preset {}{}\n{}", *preset,
               config_path->empty() ? "" : " --config " + *config_path, OptionsYaml(config));
    exit_code = 0;
  });
}

}  // namespace swarmfuse::apps
