#include "io/yaml_field.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string_view>
#include <vector>

#include "io/csv_reader.h"

namespace swarmfuse::io {
namespace {

// A key as text; a list or mapping used as a key (`? [a]`) is named rather
// than read as "" (found by fuzzing).
std::string KeyText(const YAML::Node& key) {
  if (key.IsScalar()) return key.Scalar();
  return key.IsNull() ? "~" : key.IsMap() ? "<a mapping>" : "<a list>";
}

// Within two edits (insert, delete, substitute, swap) of `known`: a typo
// rather than a key from a newer writer.
bool IsNearMiss(std::string_view key, std::string_view known) {
  if (key.size() < 4 || key.size() + 2 < known.size() || known.size() + 2 < key.size()) {
    return false;
  }
  // Optimal string alignment distance, on rows of the (short) keys.
  const size_t n = key.size(), m = known.size();
  std::vector<std::vector<int>> d(n + 1, std::vector<int>(m + 1));
  for (size_t i = 0; i <= n; ++i) d[i][0] = static_cast<int>(i);
  for (size_t j = 0; j <= m; ++j) d[0][j] = static_cast<int>(j);
  for (size_t i = 1; i <= n; ++i) {
    for (size_t j = 1; j <= m; ++j) {
      const int cost = key[i - 1] == known[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && key[i - 1] == known[j - 2] && key[i - 2] == known[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[n][m] <= 2;
}

}  // namespace

std::string FormatYamlProblem(const YamlProblem& p) {
  std::string out = p.file;
  if (p.line > 0) out += ":" + std::to_string(p.line);
  if (p.line > 0 && p.column > 0) out += ":" + std::to_string(p.column);
  out += ": ";
  if (!p.field.empty()) out += "field '" + p.field + "': ";
  return out + p.message;
}

YamlError::YamlError(YamlProblem problem)
    : std::runtime_error(FormatYamlProblem(problem)), problem_(std::move(problem)) {}

std::shared_ptr<YamlReport> YamlReport::Throwing(
    std::string file, std::function<void(const YamlProblem&)> on_warning) {
  std::shared_ptr<YamlReport> r(new YamlReport());
  r->file_ = std::move(file);
  r->on_warning_ = std::move(on_warning);
  return r;
}

std::shared_ptr<YamlReport> YamlReport::ToSink(std::string file, IssueSink& sink) {
  std::shared_ptr<YamlReport> r(new YamlReport());
  r->file_ = std::move(file);
  r->sink_ = &sink;
  return r;
}

void YamlReport::Error(YamlProblem p) const {
  if (!sink_) throw YamlError(std::move(p));
  sink_->Error({p.file, p.line, p.field, p.message});
}

void YamlReport::Warning(YamlProblem p) const {
  if (sink_) {
    sink_->Warning({p.file, p.line, p.field, p.message});
  } else if (on_warning_) {
    on_warning_(p);
  }
}

YamlField::YamlField(YAML::Node node, std::string path, std::shared_ptr<const YamlReport> report,
                     YAML::Mark parent_mark, bool at_parent)
    // A missing key of a const node is a "zombie" that throws on every
    // query; an undefined node answers them (absent, no type).
    : node_(node.IsDefined() ? std::move(node) : YAML::Node(YAML::NodeType::Undefined)),
      path_(std::move(path)),
      report_(std::move(report)),
      parent_mark_(parent_mark),
      at_parent_(at_parent) {}

YAML::Mark YamlField::Where() const {
  return !at_parent_ && node_.IsDefined() && node_.Mark().line >= 0 ? node_.Mark() : parent_mark_;
}

std::string YamlField::Text() const {
  if (node_.IsScalar()) return node_.Scalar();
  if (node_.IsSequence()) return "a list";
  if (node_.IsMap()) return "a mapping";
  return "nothing";
}

int YamlField::line() const {
  const YAML::Mark m = Where();
  return m.line >= 0 ? m.line + 1 : 0;
}

YamlProblem YamlField::Problem(const std::string& message) const {
  const YAML::Mark m = Where();
  YamlProblem p;
  p.file = report_->file();
  p.line = m.line >= 0 ? m.line + 1 : 0;
  p.column = m.line >= 0 ? m.column + 1 : 0;
  p.field = path_;
  p.message = message;
  return p;
}

bool YamlField::Error(const std::string& message) const {
  report_->Error(Problem(message));
  return false;
}

void YamlField::Fail(const std::string& message) const {
  YamlProblem p = Problem(message);
  report_->Error(p);
  throw YamlError(std::move(p));  // a collecting report does not throw
}

void YamlField::Warning(const std::string& message) const { report_->Warning(Problem(message)); }

std::string YamlField::Join(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

bool YamlField::Has(const std::string& key) const {
  return node_.IsMap() && Const()[key].IsDefined();
}

YamlField YamlField::operator[](const std::string& key) const {
  const YAML::Mark mark = Where();
  if (!node_.IsMap())
    return YamlField(YAML::Node(YAML::NodeType::Undefined), Join(key), report_, mark);
  const YAML::Node value = Const()[key];
  if (value.IsDefined() && value.IsNull()) {
    // yaml-cpp puts an empty value at the next token (often the next line):
    // locate it at its key instead.
    for (const auto& kv : node_) {
      if (kv.first.IsScalar() && kv.first.Scalar() == key) {
        return YamlField(value, Join(key), report_, kv.first.Mark(), /*at_parent=*/true);
      }
    }
  }
  return YamlField(value, Join(key), report_, mark);
}

YamlField YamlField::operator[](size_t i) const {
  return YamlField(Const()[i], path_ + "[" + std::to_string(i) + "]", report_, node_.Mark());
}

std::vector<std::pair<YamlField, YamlField>> YamlField::Entries() const {
  std::vector<std::pair<YamlField, YamlField>> out;
  if (!node_.IsMap()) return out;
  for (const auto& kv : node_) {
    const std::string key = KeyText(kv.first);
    out.emplace_back(YamlField(kv.first, Join(key), report_, node_.Mark()),
                     YamlField(kv.second, Join(key), report_, node_.Mark()));
  }
  return out;
}

bool YamlField::ExpectUniqueKeys() const {
  std::set<std::string> seen;
  bool ok = true;
  for (const auto& [key, value] : Entries()) {
    if (!seen.insert(KeyText(key.node_)).second) ok = key.Error("key given twice");
  }
  return ok;
}

bool YamlField::ExpectMap(const std::vector<std::string>& known, bool unknown_is_error) const {
  if (!present() || node_.IsNull()) return true;
  if (!node_.IsMap()) return Error("expected a mapping");
  bool ok = ExpectUniqueKeys();
  std::string list;
  for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
  std::set<std::string> reported;
  for (const auto& [key, value] : Entries()) {
    const std::string name = KeyText(key.node_);
    if (std::find(known.begin(), known.end(), name) != known.end()) continue;
    if (!reported.insert(name).second) continue;
    const auto near = std::find_if(known.begin(), known.end(),
                                   [&](const std::string& k) { return IsNearMiss(name, k); });
    if (near != known.end()) {
      // A misspelt known key is an error: its value would be dropped.
      ok = key.Error(fmt::format("unknown field; did you mean '{}'?", Join(*near)));
    } else if (unknown_is_error) {
      ok = key.Error("unknown field (known: " + list + ")");
    } else {
      key.Warning("unknown key, ignored");
    }
  }
  return ok;
}

bool YamlField::ExpectSequence() const { return node_.IsSequence() || Error("expected a list"); }

bool YamlField::Read(double* out) const {
  double v = 0;
  if (!node_.IsScalar() || !ParseDouble(node_.Scalar(), v) || !std::isfinite(v)) {
    return Error(fmt::format("expected a finite number, got '{}'", Text()));
  }
  *out = v;
  return true;
}

bool YamlField::ReadWithin(double* out, double max_abs, const std::string& note) const {
  double v = 0;
  if (!Read(&v)) return false;
  if (!(std::abs(v) <= max_abs)) {
    return Error(fmt::format("expected a number within ±{:g}, got '{}'{}", max_abs, Text(), note));
  }
  *out = v;
  return true;
}

bool YamlField::ReadWithin(Eigen::Vector3d* out, double max_abs, const std::string& note) const {
  if (!node_.IsSequence() || node_.size() != 3) {
    return Error("expected a list of 3 numbers [x, y, z]");
  }
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!(*this)[static_cast<size_t>(i)].ReadWithin(&v[i], max_abs, note)) return false;
  }
  *out = v;
  return true;
}

bool YamlField::Read(int64_t* out) const {
  int64_t v = 0;
  const std::string s = node_.IsScalar() ? node_.Scalar() : std::string();
  std::string_view t(s);
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || ec != std::errc() || ptr != t.data() + t.size()) {
    return Error(fmt::format("expected an integer, got '{}'", Text()));
  }
  *out = v;
  return true;
}

bool YamlField::Read(int* out) const {
  int64_t v = 0;
  if (!Read(&v)) return false;
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
    return Error(fmt::format("integer {} is out of range", v));
  }
  *out = static_cast<int>(v);
  return true;
}

bool YamlField::Read(uint64_t* out) const {
  const std::string s = node_.IsScalar() ? node_.Scalar() : std::string();
  uint64_t v = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || ptr != s.data() + s.size()) {
    return Error(fmt::format("expected a non-negative integer, got '{}'", Text()));
  }
  *out = v;
  return true;
}

bool YamlField::Read(bool* out) const {
  try {
    if (node_.IsScalar()) {
      *out = node_.as<bool>();
      return true;
    }
  } catch (const YAML::Exception&) {
  }
  return Error(fmt::format("expected true or false, got '{}'", Text()));
}

bool YamlField::Read(std::string* out) const {
  if (!node_.IsScalar()) return Error("expected a string, got " + Text());
  *out = node_.Scalar();
  return true;
}

bool YamlField::Read(Eigen::Vector3d* out) const {
  if (!node_.IsSequence() || node_.size() != 3) {
    return Error("expected a list of 3 numbers [x, y, z]");
  }
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!(*this)[i].Read(&v[i])) return false;
  }
  *out = v;
  return true;
}

bool YamlField::Read(Eigen::Vector2d* out) const {
  if (!node_.IsSequence() || node_.size() != 2) return Error("expected a list of 2 numbers [x, y]");
  Eigen::Vector2d v;
  for (int i = 0; i < 2; ++i) {
    if (!(*this)[i].Read(&v[i])) return false;
  }
  *out = v;
  return true;
}

namespace {

template <typename T>
T ReadOrThrow(const YamlField& f) {
  T v{};
  if (!f.Read(&v)) f.Fail("unreadable");  // a collecting report came back
  return v;
}

}  // namespace

double YamlField::Double() const { return ReadOrThrow<double>(*this); }
int64_t YamlField::Int() const { return ReadOrThrow<int64_t>(*this); }
bool YamlField::Bool() const { return ReadOrThrow<bool>(*this); }
std::string YamlField::String() const { return ReadOrThrow<std::string>(*this); }
Eigen::Vector3d YamlField::Vec3() const { return ReadOrThrow<Eigen::Vector3d>(*this); }
Eigen::Vector2d YamlField::Vec2() const { return ReadOrThrow<Eigen::Vector2d>(*this); }

YamlDocument YamlDocument::Parse(const std::string& text,
                                 std::shared_ptr<const YamlReport> report) {
  YamlDocument doc;
  doc.report_ = std::move(report);
  try {
    doc.root_ = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    YamlProblem p;
    p.file = doc.report_->file();
    p.line = e.mark.line >= 0 ? e.mark.line + 1 : 0;
    p.column = e.mark.line >= 0 ? e.mark.column + 1 : 0;
    p.message = "invalid YAML: " + e.msg;
    doc.report_->Error(p);
    doc.root_ = YAML::Node();
  }
  return doc;
}

YamlDocument YamlDocument::Load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw YamlError({path, 0, 0, "", "cannot open file"});
  std::stringstream ss;
  ss << in.rdbuf();
  return Parse(ss.str(), path);
}

}  // namespace swarmfuse::io
