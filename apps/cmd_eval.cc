#include <fmt/core.h>
#include <fmt/os.h>

#include "apps/commands.h"
#include "eval/metrics.h"
#include "eval/results_io.h"
#include "io/atomic_file.h"
#include "io/log_reader.h"

namespace swarmfuse::apps {

void AddEvalCommand(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("eval", "Score a run's estimates against the log's ground truth");
  auto log_dir = std::make_shared<std::string>();
  auto results = std::make_shared<std::string>();
  auto json = std::make_shared<std::string>();
  auto settle = std::make_shared<double>(0.0);
  cmd->add_option("--log", *log_dir, "Swarm log directory (with groundtruth.csv)")->required();
  cmd->add_option("--results", *results, "Results directory of `swarmfuse run`")->required();
  cmd->add_option("--json", *json, "Write the metrics as JSON (docs/eval.md)");
  cmd->add_option("--settle", *settle, "Skip this many seconds after each initialization")
      ->capture_default_str();
  cmd->callback([=, &exit_code]() {
    const SwarmLog log = io::ReadLog(*log_dir);
    const eval::ReplayResult r = eval::ReadResults(*results);
    eval::EvalOptions opts;
    opts.settle_s = *settle;
    const eval::EvalReport report = eval::Evaluate(log, r, opts);
    fmt::print("{}", eval::FormatReport(report));
    if (!json->empty()) io::WriteFileAtomic(*json, eval::ToJson(report).dump(2) + "\n");
    if (report.nothing_scored()) {
      // RMSE of nothing is not 0: a script must not read this as a result.
      fmt::print(stderr, "error: {}\n", eval::NothingScoredMessage(report));
      exit_code = 1;
      return;
    }
    exit_code = 0;
  });
}

}  // namespace swarmfuse::apps
