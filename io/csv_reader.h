// A fast, strict reader for the numeric CSV files of a log: the whole file is
// read at once, split on commas without copies, and numbers are parsed with
// std::from_chars. Problems go to an IssueSink with file, line and column.
// No quoting: fields never contain commas. Lines end in \n, \r\n or \r.
#ifndef SWARMFUSE_IO_CSV_READER_H_
#define SWARMFUSE_IO_CSV_READER_H_

#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "io/line_scanner.h"
#include "io/log_error.h"

namespace swarmfuse::io {

// Whole content of a file, or nullopt if it cannot be opened.
std::optional<std::string> ReadFileText(const std::filesystem::path& path);

// Strict number parsing of a whole field (no surrounding text).
bool ParseDouble(std::string_view s, double& out);  // any double incl. nan/inf
bool ParseInt(std::string_view s, int& out);

class CsvReader {
 public:
  // `file` names the file in messages; `text` is its content.
  CsvReader(std::string file, std::string text, IssueSink& sink);

  // Reads the first non-blank line as the header. Reports and returns false
  // for an empty file or a column named twice.
  bool ReadHeader();
  const std::vector<std::string>& columns() const { return columns_; }
  int header_line() const { return header_line_; }
  // Index of a column, or -1.
  int Find(std::string_view name) const;
  // Like Find, but reports a missing column.
  int Require(std::string_view name);
  // Warns about each header column not in `known`.
  void WarnUnknownColumns(std::initializer_list<std::string_view> known);

  // Advances to the next data row, skipping blank lines. Rows with the wrong
  // number of fields or a repeated header are reported and skipped. Returns
  // false at the end of the file.
  bool Next();
  int line() const { return line_; }
  // Bytes of the file, to size output containers.
  size_t size_bytes() const { return text_.size(); }
  std::string_view Field(int col) const { return fields_[col]; }

  // Field parsers for the current row. On bad input they report an error at
  // (line, column) and return false; the caller then skips the row.
  bool GetDouble(int col, double& out);                  // finite number
  bool GetDouble(int col, double& out, double max_abs);  // finite, |x| <= max_abs
  bool GetOptionalDouble(int col, double& out);          // col -1 or empty: out unchanged
  bool GetInt(int col, int& out);
  bool GetOptionalInt(int col, int& out);  // col -1 or empty: out unchanged

  // Reports an error on the current line; col -1 for the whole line.
  void Error(int col, std::string message);
  // Same for several columns at once, e.g. "qx,qy,qz,qw".
  void Error(std::string columns, std::string message);
  const std::string& file() const { return file_; }
  IssueSink& sink() { return sink_; }

 private:
  // Splits the next non-blank line into fields_; false at the end.
  bool NextLine();

  std::string file_;
  std::string text_;
  IssueSink& sink_;
  LineScanner scanner_;
  int line_ = 0;
  int header_line_ = 0;
  std::vector<std::string> columns_;
  std::vector<std::string_view> fields_;
};

}  // namespace swarmfuse::io

#endif  // SWARMFUSE_IO_CSV_READER_H_
