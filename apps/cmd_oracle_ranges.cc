// swarmfuse oracle-ranges --log IN --out OUT --mode exact|gauss|inliers:
// a copy of a log with its UWB ranges rewritten from its ground truth, to
// measure how much of an estimator's error the ranges cause. A diagnostic:
// the copy's provenance says so, and none of its figures is a result.
#include <fmt/core.h>

#include <string>

#include "apps/commands.h"
#include "apps/provenance.h"
#include "io/importers/range_oracle.h"
#include "io/log_reader.h"
#include "io/log_writer.h"

namespace swarmfuse::apps {

void AddOracleRangesCommand(CLI::App& app, int& exit_code) {
  struct Args {
    std::string log, out;
    importers::RangeOracleOptions oracle;
    bool force = false;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("oracle-ranges",
                                 "Copy a log with its ranges rewritten from the ground truth (a "
                                 "diagnostic, docs/datasets.md)");
  cmd->add_option("--log", a->log, "Log directory with groundtruth.csv")->required();
  cmd->add_option("--out", a->out, "Log directory to write")->required();
  cmd->add_option_function<std::string>(
         "--mode",
         [a](const std::string& name) {
           const auto mode = importers::RangeOracleModeFromName(name);
           if (!mode) {
             throw CLI::ValidationError("--mode",
                                        fmt::format("unknown mode '{}' (expected one of: {})", name,
                                                    importers::RangeOracleModeNames()));
           }
           a->oracle.mode = *mode;
         },
         "exact: the true antenna distance; gauss: the truth + N(0, value²); inliers: the log's "
         "ranges within value of the truth")
      ->required();
  cmd->add_option("--value", a->oracle.value, "gauss: σ [m]; inliers: the largest error kept [m]");
  cmd->add_option("--seed", a->oracle.seed, "Seed of the gauss noise")->capture_default_str();
  cmd->add_flag("--force", a->force, "Write into --out even if it is not empty");
  cmd->callback([a, &exit_code]() {
    if (!OutputDirUsable(a->out, a->force)) {
      exit_code = 1;
      return;
    }
    SwarmLog log = io::ReadLog(a->log);
    const importers::RangeOracleCounts c = importers::RewriteRangesFromTruth(log, a->oracle);
    const std::string what = importers::DescribeRangeOracle(a->oracle);
    std::string& notes = log.meta.provenance.notes;
    notes += fmt::format(
        "{}ORACLE: ranges rewritten from the ground truth (oracle-ranges {}), "
        "a diagnostic: no figure from this log is a result.",
        notes.empty() ? "" : " ", what);
    io::WriteLog(log, a->out);
    fmt::print("{}: {} ranges read, {} rewritten, {} dropped, {} without truth kept ({})\n", a->out,
               c.read, c.rewritten, c.dropped, c.no_truth, what);
    exit_code = 0;
  });
}

}  // namespace swarmfuse::apps
