// Reads the text tables of public datasets: comma-separated files with a
// header (quoted fields allowed, as MiLUV's "(11, 2)"), and whitespace
// separated ones with '#' comment lines (MRCLAM). Strict: the first problem
// throws io::LogError naming the file, line and column.
#ifndef SWARMFUSE_IO_IMPORTERS_TABLE_READER_H_
#define SWARMFUSE_IO_IMPORTERS_TABLE_READER_H_

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "io/line_scanner.h"
#include "io/log_error.h"

namespace swarmfuse::importers {

struct TableFormat {
  // Fields split on runs of spaces and tabs instead of commas.
  bool whitespace = false;
  // Lines whose first non-blank character is this are skipped; 0 for none.
  char comment = '\0';
  // Column names when the file has no header line; empty: the first data line
  // is the header.
  std::vector<std::string> columns;
  // Rows may carry more fields than there are columns (extra ones ignored).
  bool allow_extra_fields = false;
};

class TableReader {
 public:
  // Reads the whole file; throws io::LogError when it cannot be read or has
  // no header.
  TableReader(const std::filesystem::path& path, TableFormat format = {});

  const std::string& file() const { return file_; }
  const std::vector<std::string>& columns() const { return columns_; }
  // Index of a column, or -1.
  int Find(std::string_view name) const;
  // Like Find, but throws when the column is missing.
  int Require(std::string_view name) const;

  // Advances to the next data row; false at the end. Throws on a row with too
  // few fields.
  bool Next();
  int line() const { return line_; }
  std::string_view Field(int col) const { return fields_[col]; }

  // Field parsers for the current row; they throw io::LogError on bad input.
  double Double(int col) const;  // finite number
  // Finite, |x| <= max_abs (the log format's plausibility limits).
  double Double(int col, double max_abs) const;
  // A time stamp: finite, within ±io::kMaxAbsTimeS, and within
  // io::kMaxLogSpanS of the file's first stamp (a corrupt stamp would make
  // the log span centuries).
  double Stamp(int col);
  double OptionalDouble(int col, double fallback) const;  // col -1, empty or nan: fallback
  int Int(int col) const;

  // An error at the current row (col -1: the whole line), to throw.
  io::LogError Error(int col, const std::string& message) const;
  // Throws at (line, col) when a range is beyond the log format's limit:
  // such a value is corrupt, and a log holding it would fail validation.
  void RequireRangeWithinLimit(int col, double range_m) const;

 private:
  bool NextLine();

  std::string file_;
  TableFormat format_;
  std::string text_;
  io::LineScanner scanner_;
  int line_ = 0;
  std::vector<std::string> columns_;
  std::vector<std::string_view> fields_;
  std::vector<std::string> unquoted_;  // storage for fields that had quotes
  std::optional<double> first_stamp_;
  int first_stamp_line_ = 0;
};

}  // namespace swarmfuse::importers

#endif  // SWARMFUSE_IO_IMPORTERS_TABLE_READER_H_
