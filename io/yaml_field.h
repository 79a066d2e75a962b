// The one YAML field reader: run configs, experiment configs, scenario files
// and meta.yaml all read their fields through it.
//
// A YamlField is one node of a document with the dotted path that led to it
// ("estimator.keyframes.td0_m", "drones[2].start"), so every problem names
// the file, the line and column, and the field. An absent field is located
// at its parent. Problems go to the document's report: a throwing one (the
// first error throws YamlError; config files) or one that collects into an
// IssueSink (meta.yaml, where a log validator lists every problem).
//
//   YamlDocument doc = YamlDocument::Parse(text, "run.yaml");
//   YamlField root = doc.root();
//   root.ExpectMap({"estimator", "threads"});
//   root.Get("threads", &threads);
//   YamlField est = root["estimator"];  // absent: an empty section
#ifndef SWARMFUSE_IO_YAML_FIELD_H_
#define SWARMFUSE_IO_YAML_FIELD_H_

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "io/log_error.h"

namespace swarmfuse::io {

// One problem of a YAML document. line and column are 1-based (0: unknown).
struct YamlProblem {
  std::string file;
  int line = 0;
  int column = 0;
  std::string field;  // dotted path; empty for the document itself
  std::string message;
};

// "run.yaml:3:5: field 'estimator.td0_m': must be > 0, got -1".
std::string FormatYamlProblem(const YamlProblem& p);

class YamlError : public std::runtime_error {
 public:
  explicit YamlError(YamlProblem problem);
  const YamlProblem& problem() const { return problem_; }

 private:
  YamlProblem problem_;
};

// Where the fields of one document send their problems.
class YamlReport {
 public:
  // Throws YamlError on the first error; warnings go to `on_warning`.
  static std::shared_ptr<YamlReport> Throwing(
      std::string file, std::function<void(const YamlProblem&)> on_warning = {});
  // Sends errors and warnings to `sink` as LogIssues (field as the column).
  static std::shared_ptr<YamlReport> ToSink(std::string file, IssueSink& sink);

  const std::string& file() const { return file_; }
  void Error(YamlProblem p) const;
  void Warning(YamlProblem p) const;

 private:
  YamlReport() = default;
  std::string file_;
  IssueSink* sink_ = nullptr;
  std::function<void(const YamlProblem&)> on_warning_;
};

class YamlField {
 public:
  YamlField(YAML::Node node, std::string path, std::shared_ptr<const YamlReport> report,
            YAML::Mark parent_mark = YAML::Mark(), bool at_parent = false);
  // YAML::Node assignment would overwrite the node inside the document.
  YamlField(const YamlField&) = default;
  YamlField& operator=(const YamlField&) = delete;

  const std::string& path() const { return path_; }
  // Given in the file (`key:` with nothing after it is given, as null: an
  // empty section, but no number).
  bool present() const { return node_.IsDefined(); }
  bool IsMap() const { return node_.IsMap(); }
  bool IsSequence() const { return node_.IsSequence(); }
  bool IsScalar() const { return node_.IsScalar(); }
  size_t size() const { return node_.size(); }
  // The scalar text, or a description of what is there instead.
  std::string Text() const;
  int line() const;  // 1-based, of this node or (absent) of its parent

  bool Has(const std::string& key) const;
  // A child of a mapping; absent keys give an absent field (an empty section).
  YamlField operator[](const std::string& key) const;
  YamlField operator[](size_t i) const;
  // (key, value) pairs of a mapping, in file order.
  std::vector<std::pair<YamlField, YamlField>> Entries() const;

  // A mapping whose keys must all be in `known`, each given once. An absent
  // or null field is an empty mapping. Unknown keys are errors, or warnings when
  // `unknown_is_error` is false (a newer writer may add some); a key within two
  // edits of a known one is a typo, and an error either way ("did you mean").
  // False when this is not a mapping or has errors.
  bool ExpectMap(const std::vector<std::string>& known, bool unknown_is_error = true) const;
  // Only that no key is given twice (yaml-cpp would silently use the first).
  bool ExpectUniqueKeys() const;
  bool ExpectSequence() const;

  // Typed reads of this field: set *out and return true, or report and
  // return false. Numbers must be finite.
  bool Read(double* out) const;
  bool Read(int* out) const;
  bool Read(int64_t* out) const;
  bool Read(uint64_t* out) const;
  bool Read(bool* out) const;
  bool Read(std::string* out) const;
  bool Read(Eigen::Vector3d* out) const;  // [x, y, z]
  bool Read(Eigen::Vector2d* out) const;  // [x, y]
  // A finite number with |*out| <= max_abs; `note` follows the error (why the
  // limit, e.g. the plausibility limits of docs/log-format.md).
  bool ReadWithin(double* out, double max_abs, const std::string& note = "") const;
  bool ReadWithin(Eigen::Vector3d* out, double max_abs, const std::string& note = "") const;
  // An optional key: absent leaves *out unchanged and is fine.
  template <typename T>
  bool Get(const std::string& key, T* out) const {
    return !Has(key) || (*this)[key].Read(out);
  }

  // Value accessors for throwing reports: read or fail.
  double Double() const;
  int64_t Int() const;
  bool Bool() const;
  std::string String() const;
  Eigen::Vector3d Vec3() const;
  Eigen::Vector2d Vec2() const;

  // Reports an error at this field (a throwing report throws) and returns
  // false; Fail never returns.
  bool Error(const std::string& message) const;
  [[noreturn]] void Fail(const std::string& message) const;
  void Warning(const std::string& message) const;

 private:
  YamlProblem Problem(const std::string& message) const;
  // Where problems of this field are located: the node, or (absent, or
  // given empty) parent_mark_.
  YAML::Mark Where() const;
  std::string Join(const std::string& key) const;
  // Lookups through a const node never insert keys.
  const YAML::Node& Const() const { return node_; }

  YAML::Node node_;
  std::string path_;
  std::shared_ptr<const YamlReport> report_;
  YAML::Mark parent_mark_;
  bool at_parent_ = false;  // located at parent_mark_ (an empty value: at its key)
};

// A parsed document: syntax errors become YamlErrors with the line and column.
class YamlDocument {
 public:
  static YamlDocument Parse(const std::string& text, std::shared_ptr<const YamlReport> report);
  static YamlDocument Parse(const std::string& text, const std::string& file) {
    return Parse(text, YamlReport::Throwing(file));
  }
  // Reads a file; YamlError ("cannot open") when it cannot be read.
  static YamlDocument Load(const std::string& path);

  YamlField root() const { return YamlField(root_, "", report_); }
  bool empty() const { return !root_.IsDefined() || root_.IsNull(); }

 private:
  YAML::Node root_;
  std::shared_ptr<const YamlReport> report_;
};

}  // namespace swarmfuse::io

#endif  // SWARMFUSE_IO_YAML_FIELD_H_
