#include "io/importers/table_reader.h"

#include <fmt/format.h>

#include <cmath>
#include <cstring>

#include "io/csv_reader.h"
#include "io/log_format.h"

namespace swarmfuse::importers {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

std::string Shorten(std::string_view s) {
  return s.size() > 40 ? std::string(s.substr(0, 40)) + "..." : std::string(s);
}

}  // namespace

TableReader::TableReader(const std::filesystem::path& path, TableFormat format)
    : file_(path.string()), format_(std::move(format)) {
  std::optional<std::string> text = io::ReadFileText(path);
  if (!text) {
    throw io::LogError(
        {file_, 0, "",
         std::filesystem::exists(path) ? "cannot read the file" : "file does not exist"});
  }
  text_ = std::move(*text);
  if (!format_.columns.empty()) {
    columns_ = format_.columns;
    return;
  }
  if (!NextLine()) throw io::LogError({file_, 0, "", "file is empty; expected a header line"});
  columns_.assign(fields_.begin(), fields_.end());
}

bool TableReader::NextLine() {
  std::string_view raw;
  while (scanner_.Next(text_, raw)) {
    line_ = scanner_.line_number();
    const std::string_view line = Trim(raw);
    if (line.empty() || (format_.comment != '\0' && line.front() == format_.comment)) continue;
    fields_.clear();
    unquoted_.clear();
    if (format_.whitespace) {
      size_t i = 0;
      while (i < line.size()) {
        while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
        const size_t start = i;
        while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
        if (i > start) fields_.push_back(line.substr(start, i - start));
      }
      return true;
    }
    // Comma separated; a field in double quotes may hold commas ("" is a quote).
    unquoted_.reserve(line.size());  // keeps views into it valid
    size_t i = 0;
    while (true) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      if (i < line.size() && line[i] == '"') {
        std::string value;
        ++i;
        bool closed = false;
        while (i < line.size()) {
          if (line[i] == '"') {
            if (i + 1 < line.size() && line[i + 1] == '"') {
              value += '"';
              i += 2;
              continue;
            }
            closed = true;
            ++i;
            break;
          }
          value += line[i++];
        }
        if (!closed) {
          throw io::LogError({file_, line_, "", "unterminated quoted field"});
        }
        while (i < line.size() && line[i] != ',') ++i;  // text after the quote is dropped
        unquoted_.push_back(std::move(value));
        fields_.push_back(unquoted_.back());
      } else {
        const size_t comma = line.find(',', i);
        const size_t end = comma == std::string_view::npos ? line.size() : comma;
        fields_.push_back(Trim(line.substr(i, end - i)));
        i = end;
      }
      if (i >= line.size()) break;
      ++i;  // the comma
      if (i == line.size()) {
        fields_.push_back(std::string_view());
        break;
      }
    }
    return true;
  }
  return false;
}

int TableReader::Find(std::string_view name) const {
  for (size_t i = 0; i < columns_.size(); ++i) {
    if (columns_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

int TableReader::Require(std::string_view name) const {
  const int col = Find(name);
  if (col < 0) {
    throw io::LogError(
        {file_, format_.columns.empty() ? 1 : 0, std::string(name), "required column is missing"});
  }
  return col;
}

bool TableReader::Next() {
  if (!NextLine()) return false;
  const size_t n = columns_.size();
  if (fields_.size() < n || (fields_.size() > n && !format_.allow_extra_fields)) {
    throw io::LogError(
        {file_, line_, "", fmt::format("expected {} fields, got {}", n, fields_.size())});
  }
  return true;
}

io::LogError TableReader::Error(int col, const std::string& message) const {
  return io::LogError({file_, line_,
                       col >= 0 && col < static_cast<int>(columns_.size()) ? columns_[col] : "",
                       message});
}

void TableReader::RequireRangeWithinLimit(int col, double range_m) const {
  if (range_m > io::kMaxAbsPositionM) {
    throw Error(col, fmt::format("expected a range within {:g} m, got {:g} (beyond the "
                                 "plausibility limits of docs/log-format.md)",
                                 io::kMaxAbsPositionM, range_m));
  }
}

double TableReader::Double(int col) const {
  double v;
  if (!io::ParseDouble(fields_[col], v) || !std::isfinite(v)) {
    throw Error(col, fmt::format("expected a finite number, got '{}'", Shorten(fields_[col])));
  }
  return v;
}

double TableReader::Double(int col, double max_abs) const {
  const double v = Double(col);
  if (!(std::abs(v) <= max_abs)) {
    throw Error(col, fmt::format("expected a number within ±{:g}, got '{}' (a corrupt value?)",
                                 max_abs, Shorten(fields_[col])));
  }
  return v;
}

double TableReader::Stamp(int col) {
  const double t = Double(col, io::kMaxAbsTimeS);
  if (!first_stamp_) {
    first_stamp_ = t;
    first_stamp_line_ = line_;
  } else if (!(std::abs(t - *first_stamp_) <= io::kMaxLogSpanS)) {
    throw Error(col, fmt::format("time {} is {:.3g} s from the file's first stamp {} (line {}); a "
                                 "log spans at most {:g} s (a corrupt stamp?)",
                                 t, std::abs(t - *first_stamp_), *first_stamp_, first_stamp_line_,
                                 io::kMaxLogSpanS));
  }
  return t;
}

double TableReader::OptionalDouble(int col, double fallback) const {
  if (col < 0 || fields_[col].empty()) return fallback;
  double v;
  if (!io::ParseDouble(fields_[col], v) || std::isinf(v)) {
    throw Error(col, fmt::format("expected a number or nothing, got '{}'", Shorten(fields_[col])));
  }
  return std::isnan(v) ? fallback : v;
}

int TableReader::Int(int col) const {
  int v;
  if (io::ParseInt(fields_[col], v)) return v;
  // Some files write integer ids as "5.0".
  double d;
  if (io::ParseDouble(fields_[col], d) && std::isfinite(d) && d == std::floor(d) &&
      std::abs(d) < 2e9) {
    return static_cast<int>(d);
  }
  throw Error(col, fmt::format("expected an integer, got '{}'", Shorten(fields_[col])));
}

}  // namespace swarmfuse::importers
