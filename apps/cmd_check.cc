// swarmfuse check --log DIR: validates a log with the same checks every
// command applies when it reads one, and summarizes it.
#include <fmt/core.h>

#include <string>

#include "apps/commands.h"
#include "io/log_error.h"
#include "io/log_reader.h"
#include "io/log_summary.h"

namespace swarmfuse::apps {

void AddCheckCommand(CLI::App& app, int& exit_code) {
  struct Args {
    std::string log;
    int max_errors = 20;
    bool no_warnings = false;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "check", "Validate a log directory: print its summary, or every error found");
  cmd->add_option("--log", args->log, "Log directory (meta.yaml, vio.csv, ...)")->required();
  cmd->add_option("--max-errors", args->max_errors, "Errors listed per file; the rest are counted")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("--no-warnings", args->no_warnings, "Do not print warnings");
  cmd->callback([args, &exit_code]() {
    io::ValidateOptions options;
    options.max_errors_per_file = args->max_errors;
    const io::ValidationReport report = io::ValidateLog(args->log, options);
    if (!args->no_warnings) {
      for (const io::LogIssue& w : report.warnings) {
        fmt::print(stderr, "warning: {}\n", io::FormatIssue(w));
      }
      if (report.suppressed_warnings > 0) {
        fmt::print(stderr, "... and {} more warning{}\n", report.suppressed_warnings,
                   report.suppressed_warnings == 1 ? "" : "s");
      }
    }
    if (!report.ok()) {
      for (const io::LogIssue& e : report.errors)
        fmt::print(stderr, "error: {}\n", io::FormatIssue(e));
      if (report.suppressed_errors > 0) {
        fmt::print(stderr, "... and {} more error{} (raise --max-errors to list them)\n",
                   report.suppressed_errors, report.suppressed_errors == 1 ? "" : "s");
      }
      const size_t total = report.errors.size() + static_cast<size_t>(report.suppressed_errors);
      fmt::print(stderr, "{}: INVALID, {} error{}\n", args->log, total, total == 1 ? "" : "s");
      exit_code = 1;
      return;
    }
    fmt::print("{}: OK\n{}", args->log, io::FormatSummary(*report.summary));
    exit_code = 0;
  });
}

}  // namespace swarmfuse::apps
