#include "io/log_error.h"

#include <fmt/core.h>

#include <utility>

namespace swarmfuse::io {

std::string FormatIssue(const LogIssue& issue) {
  std::string out = issue.file;
  if (issue.line > 0) out += fmt::format(":{}", issue.line);
  out += ": ";
  if (!issue.column.empty()) {
    // In YAML the location is a key path, in CSV one or more columns.
    const bool yaml =
        issue.file.size() >= 5 && issue.file.compare(issue.file.size() - 5, 5, ".yaml") == 0;
    const bool several = issue.column.find(',') != std::string::npos;
    out += fmt::format("{} '{}': ", yaml ? "key" : several ? "columns" : "column", issue.column);
  }
  out += issue.message;
  return out;
}

LogError::LogError(LogIssue issue)
    : std::runtime_error(FormatIssue(issue)), issue_(std::move(issue)) {}

IssueSink IssueSink::Throwing(std::function<void(const LogIssue&)> on_warning) {
  IssueSink sink;
  sink.throwing_ = true;
  sink.on_warning_ = std::move(on_warning);
  return sink;
}

IssueSink IssueSink::Collecting(int max_errors_per_file) {
  IssueSink sink;
  sink.throwing_ = false;
  sink.max_errors_per_file_ = max_errors_per_file;
  return sink;
}

void IssueSink::Error(LogIssue issue) {
  if (throwing_) throw LogError(std::move(issue));
  int& n = errors_per_file_[issue.file];
  if (n++ < max_errors_per_file_) {
    errors_.push_back(std::move(issue));
  } else {
    ++suppressed_;
  }
}

void IssueSink::Warning(LogIssue issue) {
  const int cap = throwing_ ? kMaxWarningsPerFile : max_errors_per_file_;
  if (warnings_per_file_[issue.file]++ >= cap) {
    ++suppressed_warnings_;
    return;
  }
  if (on_warning_) on_warning_(issue);
  warnings_.push_back(std::move(issue));
}

}  // namespace swarmfuse::io
