#include "io/csv_reader.h"

#include <fmt/core.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <unordered_map>
#include <utility>

namespace swarmfuse::io {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

// Quotes a field for a message, shortened so a garbage line stays readable.
std::string Quoted(std::string_view s) {
  if (s.size() > 40) return fmt::format("'{}...'", s.substr(0, 40));
  return fmt::format("'{}'", s);
}

}  // namespace

std::optional<std::string> ReadFileText(const std::filesystem::path& path) {
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) return std::nullopt;
  std::string text;
  // One allocation when the size is known; grows for pipes and the like.
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  text.resize(ec ? 0 : static_cast<size_t>(size));
  size_t used = std::fread(text.data(), 1, text.size(), f.get());
  if (used == text.size()) {
    char buf[1 << 16];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof(buf), f.get())) > 0) {
      text.resize(used);
      text.append(buf, n);
      used += n;
    }
  }
  if (std::ferror(f.get())) return std::nullopt;
  text.resize(used);
  return text;
}

bool ParseDouble(std::string_view s, double& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);  // from_chars rejects '+'
  if (s.empty()) return false;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && ptr == s.data() + s.size();
}

bool ParseInt(std::string_view s, int& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && ptr == s.data() + s.size();
}

CsvReader::CsvReader(std::string file, std::string text, IssueSink& sink)
    : file_(std::move(file)), text_(std::move(text)), sink_(sink) {}

bool CsvReader::NextLine() {
  std::string_view raw;
  while (scanner_.Next(text_, raw)) {
    line_ = scanner_.line_number();
    const std::string_view line = Trim(raw);
    if (line.empty()) continue;
    fields_.clear();
    size_t start = 0;
    while (true) {
      const size_t comma = line.find(',', start);
      if (comma == std::string_view::npos) {
        fields_.push_back(Trim(line.substr(start)));
        break;
      }
      fields_.push_back(Trim(line.substr(start, comma - start)));
      start = comma + 1;
    }
    return true;
  }
  return false;
}

bool CsvReader::ReadHeader() {
  if (!NextLine()) {
    sink_.Error({file_, 0, "", "file is empty; expected a header line"});
    return false;
  }
  header_line_ = line_;
  columns_.assign(fields_.begin(), fields_.end());
  bool ok = true;
  // A map keeps this linear: a garbage "header" can have millions of fields.
  std::unordered_map<std::string_view, size_t> first;
  for (size_t i = 0; i < columns_.size(); ++i) {
    if (columns_[i].empty()) {
      sink_.Error({file_, line_, "", fmt::format("header field {} is empty", i + 1)});
      ok = false;
      continue;
    }
    const auto [it, inserted] = first.emplace(columns_[i], i);
    if (!inserted) {
      sink_.Error({file_, line_, columns_[i],
                   fmt::format("column named twice in the header (fields {} and {})",
                               it->second + 1, i + 1)});
      ok = false;
    }
  }
  return ok;
}

int CsvReader::Find(std::string_view name) const {
  for (size_t i = 0; i < columns_.size(); ++i) {
    if (columns_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

int CsvReader::Require(std::string_view name) {
  const int col = Find(name);
  if (col < 0) {
    sink_.Error(
        {file_, header_line_, std::string(name), "required column is missing from the header"});
  }
  return col;
}

void CsvReader::WarnUnknownColumns(std::initializer_list<std::string_view> known) {
  for (const std::string& c : columns_) {
    bool found = false;
    for (std::string_view k : known) found = found || c == k;
    if (!found) sink_.Warning({file_, header_line_, c, "unknown column, ignored"});
  }
}

bool CsvReader::Next() {
  while (NextLine()) {
    if (!fields_.empty() && !columns_.empty() && fields_[0] == columns_[0]) {
      Error(-1, fmt::format("a second header line (the header is on line {})", header_line_));
      continue;
    }
    if (fields_.size() != columns_.size()) {
      const bool truncated = fields_.size() < columns_.size();
      std::string msg = fmt::format("expected {} fields as in the header, got {}", columns_.size(),
                                    fields_.size());
      if (truncated && scanner_.unterminated()) {
        msg += " (truncated last line: no final newline)";
      } else if (truncated) {
        msg += " (truncated line)";
      }
      Error(-1, std::move(msg));
      continue;
    }
    return true;
  }
  return false;
}

bool CsvReader::GetDouble(int col, double& out) {
  const std::string_view s = fields_[col];
  if (!ParseDouble(s, out) || !std::isfinite(out)) {
    Error(col, fmt::format("expected a finite number, got {}", Quoted(s)));
    return false;
  }
  return true;
}

bool CsvReader::GetDouble(int col, double& out, double max_abs) {
  if (!GetDouble(col, out)) return false;
  if (std::abs(out) <= max_abs) return true;
  Error(col, fmt::format("expected a number within ±{:g}, got {} (beyond the plausibility limits "
                         "of docs/log-format.md: a corrupt value?)",
                         max_abs, Quoted(fields_[col])));
  return false;
}

bool CsvReader::GetOptionalDouble(int col, double& out) {
  if (col < 0 || fields_[col].empty()) return true;
  return GetDouble(col, out);
}

bool CsvReader::GetInt(int col, int& out) {
  const std::string_view s = fields_[col];
  if (!ParseInt(s, out)) {
    Error(col, fmt::format("expected an integer, got {}", Quoted(s)));
    return false;
  }
  return true;
}

bool CsvReader::GetOptionalInt(int col, int& out) {
  if (col < 0 || fields_[col].empty()) return true;
  return GetInt(col, out);
}

void CsvReader::Error(int col, std::string message) {
  sink_.Error({file_, line_, col >= 0 ? columns_[col] : "", std::move(message)});
}

void CsvReader::Error(std::string columns, std::string message) {
  sink_.Error({file_, line_, std::move(columns), std::move(message)});
}

}  // namespace swarmfuse::io
