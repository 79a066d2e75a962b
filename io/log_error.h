// Errors and warnings about a swarm log on disk, located by file, line and
// column so a user can fix the file without guessing.
#ifndef SWARMFUSE_IO_LOG_ERROR_H_
#define SWARMFUSE_IO_LOG_ERROR_H_

#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace swarmfuse::io {

struct LogIssue {
  std::string file;    // path as given, e.g. "logs/run1/uwb.csv"
  int line = 0;        // 1-based; 0 when the issue is not tied to a line
  std::string column;  // CSV column or YAML key path; empty if none
  std::string message;
};

// "uwb.csv:17: column 'range_m': expected a finite number, got 'nan'".
std::string FormatIssue(const LogIssue& issue);

class LogError : public std::runtime_error {
 public:
  explicit LogError(LogIssue issue);
  const LogIssue& issue() const { return issue_; }

 private:
  LogIssue issue_;
};

// Where parsers send problems: either throws LogError on the first error
// (ReadLog) or collects errors, capped per file (ValidateLog). Parsers call
// Error() and then skip the offending row or key, so both modes share code.
// Warnings are capped per file in both modes (a garbage header line can have
// a million unknown columns).
class IssueSink {
 public:
  // Throws on the first error.
  static IssueSink Throwing(std::function<void(const LogIssue&)> on_warning = {});
  // Collects up to `max_errors_per_file` errors per file; counts the rest.
  static IssueSink Collecting(int max_errors_per_file);
  static constexpr int kMaxWarningsPerFile = 20;  // Throwing; Collecting uses its error cap

  void Error(LogIssue issue);
  void Warning(LogIssue issue);

  const std::vector<LogIssue>& errors() const { return errors_; }
  const std::vector<LogIssue>& warnings() const { return warnings_; }
  int suppressed_errors() const { return suppressed_; }
  int suppressed_warnings() const { return suppressed_warnings_; }
  bool has_errors() const { return !errors_.empty() || suppressed_ > 0; }

 private:
  IssueSink() = default;
  bool throwing_ = true;
  int max_errors_per_file_ = 0;
  std::function<void(const LogIssue&)> on_warning_;
  std::vector<LogIssue> errors_;
  std::vector<LogIssue> warnings_;
  std::map<std::string, int> errors_per_file_;
  std::map<std::string, int> warnings_per_file_;
  int suppressed_ = 0;
  int suppressed_warnings_ = 0;
};

}  // namespace swarmfuse::io

#endif  // SWARMFUSE_IO_LOG_ERROR_H_
