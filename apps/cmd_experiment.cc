// swarmfuse experiment --config EXP.yaml --out DIR: runs a grid of
// scenarios × seeds × windows × pruning × strategies (docs/experiments.md).
#include <fmt/core.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "apps/commands.h"
#include "apps/experiment.h"
#include "apps/options_table.h"
#include "apps/progress_bar.h"
#include "apps/provenance.h"

namespace swarmfuse::apps {

void AddExperimentCommand(CLI::App& app, int& exit_code) {
  struct Args {
    std::string config;
    std::string out;
    int jobs = 2;
    bool no_timeseries = false;
    bool resume = false;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "experiment",
      "Run a grid of scenarios, seeds, window sizes, pruning and marginalization strategies");
  cmd->add_option("--config", args->config, "Experiment YAML (docs/experiment.example.yaml)")
      ->required();
  cmd->add_option("--out", args->out, "Output directory (runs.csv, summary.md, timeseries/)")
      ->required();
  cmd->add_option("--jobs", args->jobs,
                  "Runs in parallel; above 1, each run uses one replay and one Ceres thread")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  cmd->add_flag("--no-timeseries", args->no_timeseries, "Skip timeseries/<run_id>.csv");
  cmd->add_flag("--resume", args->resume,
                "Keep the finished runs of an interrupted experiment in --out; run the rest");
  cmd->callback([args, &exit_code]() {
    std::ifstream in(args->config);
    if (!in) throw ConfigError(args->config + ": cannot open experiment file");
    std::stringstream text;
    text << in.rdbuf();
    const ExperimentConfig config = ParseExperimentConfig(
        text.str(), args->config, std::filesystem::path(args->config).parent_path());
    const size_t n = ExpandGrid(config).size();
    fmt::print(
        "experiment: {} scenario(s) × {} seed(s) × {} window(s) × {} pruning × {} "
        "strateg{}{} = {} runs, {} in parallel\n",
        config.scenarios.size(), config.seeds.size(), config.windows.size(), config.pruning.size(),
        config.strategies.size(), config.strategies.size() == 1 ? "y" : "ies",
        config.faults.size() > 1
            ? fmt::format(" × {} faults (clean included)", config.faults.size())
            : std::string(),
        n, std::min<size_t>(args->jobs, n));
    std::fflush(stdout);
    // Written first, so that an interrupted experiment's rows are traceable too.
    // The effective options are the grid's base: each run sets its window,
    // pruning and strategy from its runs.csv row (and its fault, if any).
    WriteProvenance(args->out, {"experiment", "", nullptr, config.base.method, "", args->config,
                                OptionsYaml(config.base)});
    ProgressBar bar("experiment");
    ExperimentOptions opts;
    opts.jobs = args->jobs;
    opts.write_timeseries = !args->no_timeseries;
    opts.resume = args->resume;
    opts.progress = [&bar](double f, const std::string& status) { bar.Update(f, status); };
    const ExperimentResult result = RunExperiment(config, opts, args->out, text.str());
    bar.Finish();
    fmt::print("{}\n", FormatSummaryMarkdown(result.rows, result.jobs));
    const std::filesystem::path out(args->out);
    fmt::print("{} runs in {:.1f} s\n  {}\n  {}\n", result.rows.size(), result.wall_s,
               (out / "runs.csv").string(), (out / "summary.md").string());
    if (opts.write_timeseries) fmt::print("  {}\n", (out / "timeseries").string() + "/");
    if (result.resumed > 0) fmt::print("  {} runs kept from before (--resume)\n", result.resumed);
    if (result.errors > 0) {
      for (const RunRow& row : result.rows) {
        if (row.status != "ok") fmt::print(stderr, "error: run {}: {}\n", row.run_id, row.status);
      }
      fmt::print(stderr, "{} of {} runs failed (runs.csv, column status)\n", result.errors,
                 result.rows.size());
      exit_code = 1;
      return;
    }
    exit_code = 0;
  });
}

}  // namespace swarmfuse::apps
