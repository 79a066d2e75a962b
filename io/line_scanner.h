// Splits a text into lines in linear time, with universal line ends: "\n",
// "\r\n" and a lone "\r" (old Mac files) all end a line. Shared by the log's
// CSV reader and the importers' table reader.
#ifndef SWARMFUSE_IO_LINE_SCANNER_H_
#define SWARMFUSE_IO_LINE_SCANNER_H_

#include <cstring>
#include <string_view>

namespace swarmfuse::io {

// It keeps offsets, not pointers, so that its owner may be moved: every call
// gets the same text again.
class LineScanner {
 public:
  // The next line of `text` without its line end; false at the end. A UTF-8
  // byte order mark at the start is skipped.
  bool Next(std::string_view text, std::string_view& line) {
    if (line_number_ == 0 && pos_ == 0 && text.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
    if (pos_ >= text.size()) return false;
    const size_t nl = NextOf(text, '\n', next_nl_);
    const size_t cr = NextOf(text, '\r', next_cr_);
    size_t end = nl;
    size_t skip = 1;
    if (cr < nl) {
      end = cr;
      skip = cr + 1 == nl ? 2 : 1;  // "\r\n" is one line end
    }
    unterminated_ = end == text.size();
    line = text.substr(pos_, end - pos_);
    pos_ = end + skip;
    ++line_number_;
    return true;
  }
  int line_number() const { return line_number_; }
  // Whether the last line returned ended the text without a line end.
  bool unterminated() const { return unterminated_; }

 private:
  // Position of the next `c` at or after pos_ (text size if none). The cache
  // only moves forward, so a file without `c` is searched once, not once per
  // line (a CR-only file made that quadratic).
  size_t NextOf(std::string_view text, char c, size_t& cache) const {
    if (cache != kUnknown && (cache >= pos_ || cache == text.size())) return cache;
    const void* p = std::memchr(text.data() + pos_, c, text.size() - pos_);
    cache = p ? static_cast<size_t>(static_cast<const char*>(p) - text.data()) : text.size();
    return cache;
  }

  static constexpr size_t kUnknown = static_cast<size_t>(-1);
  size_t pos_ = 0;
  size_t next_nl_ = kUnknown, next_cr_ = kUnknown;
  int line_number_ = 0;
  bool unterminated_ = false;
};

}  // namespace swarmfuse::io

#endif  // SWARMFUSE_IO_LINE_SCANNER_H_
