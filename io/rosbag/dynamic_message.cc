#include "io/rosbag/dynamic_message.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <sstream>

namespace swarmfuse::rosbag_io {
namespace {

using Kind = MessageSchema::Kind;
using Node = MessageSchema::Node;

struct FieldDecl {
  std::string type;  // resolved: a builtin name or "pkg/Type"
  std::string name;
  int array = MessageSchema::kNotArray;
  int line = 0;
};

struct TypeDecl {
  std::vector<FieldDecl> fields;
};

const std::map<std::string, Kind>& Builtins() {
  static const std::map<std::string, Kind> b = {
      {"bool", Kind::kBool},        {"int8", Kind::kI8},       {"byte", Kind::kI8},
      {"uint8", Kind::kU8},         {"char", Kind::kU8},       {"int16", Kind::kI16},
      {"uint16", Kind::kU16},       {"int32", Kind::kI32},     {"uint32", Kind::kU32},
      {"int64", Kind::kI64},        {"uint64", Kind::kU64},    {"float32", Kind::kF32},
      {"float64", Kind::kF64},      {"string", Kind::kString}, {"time", Kind::kTime},
      {"duration", Kind::kDuration}};
  return b;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

bool IsSeparator(std::string_view line) {
  return line.size() >= 10 && line.find_first_not_of('=') == std::string_view::npos;
}

bool ValidName(std::string_view n) {
  if (n.empty() || !std::isalpha(static_cast<unsigned char>(n[0]))) return false;
  for (char c : n) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  }
  return true;
}

[[noreturn]] void Fail(const std::string& type, int line, const std::string& what) {
  throw MessageError(fmt::format("message definition of {}: line {}: {}", type, line, what));
}

// "Point[]" in package geometry_msgs → ("geometry_msgs/Point", kVariable).
FieldDecl ResolveType(std::string_view raw, const std::string& package, const std::string& type,
                      int line) {
  FieldDecl f;
  f.line = line;
  const size_t bracket = raw.find('[');
  std::string_view base = raw.substr(0, bracket);
  if (bracket != std::string_view::npos) {
    if (raw.back() != ']') Fail(type, line, fmt::format("bad array type '{}'", raw));
    const std::string_view len = raw.substr(bracket + 1, raw.size() - bracket - 2);
    if (len.empty()) {
      f.array = MessageSchema::kVariable;
    } else {
      f.array = 0;
      for (char c : len) {
        if (!std::isdigit(static_cast<unsigned char>(c)) || f.array > 1000000) {
          Fail(type, line, fmt::format("bad array length in '{}'", raw));
        }
        f.array = f.array * 10 + (c - '0');
      }
    }
  }
  if (Builtins().count(std::string(base))) {
    f.type = std::string(base);
  } else if (base == "Header") {
    f.type = "std_msgs/Header";
  } else if (base.find('/') != std::string_view::npos) {
    f.type = std::string(base);
  } else {
    f.type = package + "/" + std::string(base);
  }
  return f;
}

// One section: a type's field lines. Constants ("int8 A=1") are skipped.
TypeDecl ParseFields(const std::vector<std::pair<int, std::string_view>>& lines,
                     const std::string& type) {
  const std::string package = type.substr(0, type.find('/'));
  TypeDecl decl;
  for (const auto& [no, raw] : lines) {
    std::string_view line = Trim(raw);
    if (line.empty() || line[0] == '#') continue;
    size_t sp = 0;
    while (sp < line.size() && !std::isspace(static_cast<unsigned char>(line[sp]))) ++sp;
    const std::string_view type_text = line.substr(0, sp);
    std::string_view rest = Trim(line.substr(sp));
    const size_t eq = rest.find('='), hash = rest.find('#');
    if (eq != std::string_view::npos && (hash == std::string_view::npos || eq < hash)) continue;
    if (hash != std::string_view::npos) rest = Trim(rest.substr(0, hash));
    if (!ValidName(rest)) Fail(type, no, fmt::format("expected 'TYPE NAME', got '{}'", line));
    FieldDecl f = ResolveType(type_text, package, type, no);
    f.name = std::string(rest);
    decl.fields.push_back(std::move(f));
  }
  return decl;
}

std::map<std::string, TypeDecl> ParseSections(const std::string& type,
                                              std::string_view definition) {
  std::map<std::string, TypeDecl> types;
  std::string current = type;
  std::vector<std::pair<int, std::string_view>> lines;
  bool expect_header = false;
  int no = 0;
  auto flush = [&]() {
    if (!current.empty()) types[current] = ParseFields(lines, current);
    lines.clear();
  };
  size_t pos = 0;
  while (pos <= definition.size()) {
    size_t end = definition.find('\n', pos);
    if (end == std::string_view::npos) end = definition.size();
    const std::string_view line = definition.substr(pos, end - pos);
    pos = end + 1;
    ++no;
    const std::string_view t = Trim(line);
    if (IsSeparator(t)) {
      flush();
      current.clear();
      expect_header = true;
    } else if (expect_header) {
      if (t.empty()) continue;
      if (t.substr(0, 4) != "MSG:")
        Fail(type, no, fmt::format("expected 'MSG: pkg/Type', got '{}'", t));
      current = std::string(Trim(t.substr(4)));
      expect_header = false;
    } else {
      lines.emplace_back(no, line);
    }
  }
  flush();
  return types;
}

}  // namespace

// Expands the type declarations into the schema tree and its leaves.
class SchemaBuilder {
 public:
  SchemaBuilder(MessageSchema& s, const std::map<std::string, TypeDecl>& types)
      : s_(s), types_(types) {}

  void Build(Node& node, const std::string& type, const std::string& prefix, int depth) {
    const auto it = types_.find(type);
    if (it == types_.end()) {
      throw MessageError(fmt::format(
          "message definition of {}: the type {} is used but not defined (no 'MSG: {}' section)",
          s_.type_, type, type));
    }
    if (depth > 32) throw MessageError(fmt::format("{}: types nest too deep", s_.type_));
    for (const FieldDecl& f : it->second.fields) {
      Node child;
      child.name = f.name;
      child.array = f.array;
      const std::string path = prefix + f.name + (f.array == MessageSchema::kNotArray ? "" : "[]");
      const auto b = Builtins().find(f.type);
      if (b != Builtins().end()) {
        child.kind = b->second;
        child.leaf = static_cast<int>(s_.leaves_.size());
        s_.leaves_.push_back({path, b->second});
      } else {
        Build(child, f.type, path + ".", depth + 1);
      }
      node.children.push_back(std::move(child));
    }
  }

 private:
  MessageSchema& s_;
  const std::map<std::string, TypeDecl>& types_;
};

MessageSchema MessageSchema::Parse(const std::string& type, std::string_view definition) {
  if (type.find('/') == std::string::npos) {
    throw MessageError(fmt::format("message type '{}' is not of the form pkg/Type", type));
  }
  MessageSchema s;
  s.type_ = type;
  const auto types = ParseSections(type, definition);
  SchemaBuilder(s, types).Build(s.root_, type, "", 0);
  return s;
}

std::vector<std::string> MessageSchema::LeafPaths() const {
  std::vector<std::string> out;
  for (const Leaf& l : leaves_) out.push_back(l.path);
  return out;
}

MessageSchema::LeafRef MessageSchema::Find(std::string_view path, bool text) const {
  // "a[2].b" → pattern "a[].b", element 2. Leaves inside arrays hold their
  // elements flat, so an index is only meaningful with one array level.
  std::string pattern;
  LeafRef ref;
  for (size_t i = 0; i < path.size(); ++i) {
    pattern += path[i];
    if (path[i] != '[') continue;
    const size_t close = path.find(']', i);
    if (close == std::string_view::npos) {
      throw MessageError(fmt::format("{}: unclosed '[' in '{}'", type_, path));
    }
    const std::string_view idx = path.substr(i + 1, close - i - 1);
    if (!idx.empty()) {
      if (idx.find_first_not_of("0123456789") != std::string_view::npos || idx.size() > 9 ||
          ref.index >= 0) {
        throw MessageError(fmt::format("{}: bad element index in '{}'", type_, path));
      }
      ref.index = std::stoi(std::string(idx));
    }
    i = close - 1;
  }
  if (ref.index >= 0 && std::count(pattern.begin(), pattern.end(), '[') > 1) {
    throw MessageError(
        fmt::format("{}: '{}': an element index needs a path with one array level", type_, path));
  }
  for (size_t i = 0; i < leaves_.size(); ++i) {
    if (leaves_[i].path != pattern) continue;
    const bool is_text = leaves_[i].kind == Kind::kString;
    if (is_text != text) {
      throw MessageError(fmt::format("{}: field '{}' is {}, not {}", type_, path,
                                     is_text ? "a string" : "a number",
                                     text ? "a string" : "a number"));
    }
    ref.leaf = static_cast<int>(i);
    return ref;
  }
  std::string list;
  for (const Leaf& l : leaves_) list += (list.empty() ? "" : ", ") + l.path;
  throw MessageError(fmt::format("{} has no field '{}' (its fields: {})", type_, path, list));
}

MessageSchema::LeafRef MessageSchema::NumericLeaf(std::string_view path) const {
  return Find(path, false);
}
MessageSchema::LeafRef MessageSchema::TextLeaf(std::string_view path) const {
  return Find(path, true);
}
bool MessageSchema::HasLeaf(std::string_view path) const {
  try {
    Find(path, false);
    return true;
  } catch (const MessageError&) {
    try {
      Find(path, true);
      return true;
    } catch (const MessageError&) {
      return false;
    }
  }
}

// Walks the serialized bytes along the schema tree.
class MessageDecoder {
 public:
  MessageDecoder(const std::string& type, const uint8_t* data, size_t size, size_t leaves)
      : type_(type), p_(data), end_(data + size) {
    out_.numbers_.resize(leaves);
    out_.texts_.resize(leaves);
  }

  DecodedMessage Run(const Node& root) {
    Fields(root);
    if (p_ != end_) {
      throw MessageError(
          fmt::format("{}: {} byte(s) left after the message (not this type?)", type_, end_ - p_));
    }
    return std::move(out_);
  }

 private:
  void Fields(const Node& n) {
    for (const Node& c : n.children) Field(c);
  }

  void Field(const Node& n) {
    if (n.array == MessageSchema::kNotArray) return One(n);
    const uint32_t count = n.array == MessageSchema::kVariable ? U32(n) : n.array;
    // A corrupt count must not allocate or loop for long: every element
    // takes at least one byte, but a message without fields takes none.
    if (n.kind == Kind::kMessage && n.children.empty()) return;
    if (count > static_cast<size_t>(end_ - p_)) Short(n);
    for (uint32_t i = 0; i < count; ++i) One(n);
  }

  void One(const Node& n) {
    if (n.kind == Kind::kMessage) return Fields(n);
    if (n.kind == Kind::kString) {
      const uint32_t len = U32(n);
      Need(n, len);
      out_.texts_[n.leaf].emplace_back(reinterpret_cast<const char*>(p_), len);
      p_ += len;
      return;
    }
    out_.numbers_[n.leaf].push_back(Scalar(n));
  }

  double Scalar(const Node& n) {
    switch (n.kind) {
      case Kind::kBool:
      case Kind::kU8:
        return Read<uint8_t>(n);
      case Kind::kI8:
        return Read<int8_t>(n);
      case Kind::kI16:
        return Read<int16_t>(n);
      case Kind::kU16:
        return Read<uint16_t>(n);
      case Kind::kI32:
        return Read<int32_t>(n);
      case Kind::kU32:
        return Read<uint32_t>(n);
      case Kind::kI64:
        return static_cast<double>(Read<int64_t>(n));
      case Kind::kU64:
        return static_cast<double>(Read<uint64_t>(n));
      case Kind::kF32:
        return Read<float>(n);
      case Kind::kF64:
        return Read<double>(n);
      case Kind::kTime: {
        const double s = Read<uint32_t>(n);
        return s + 1e-9 * Read<uint32_t>(n);
      }
      case Kind::kDuration: {
        const double s = Read<int32_t>(n);
        return s + 1e-9 * Read<int32_t>(n);
      }
      default:
        throw MessageError("unreachable");
    }
  }

  template <typename T>
  T Read(const Node& n) {
    Need(n, sizeof(T));
    T v;
    std::memcpy(&v, p_, sizeof(T));  // ROS 1 is little-endian, as x86 and ARM hosts
    p_ += sizeof(T);
    return v;
  }
  uint32_t U32(const Node& n) { return Read<uint32_t>(n); }
  void Need(const Node& n, size_t bytes) {
    if (static_cast<size_t>(end_ - p_) < bytes) Short(n);
  }
  [[noreturn]] void Short(const Node& n) {
    throw MessageError(
        fmt::format("{}: the message ends inside field '{}' (not this type?)", type_, n.name));
  }

  const std::string& type_;
  const uint8_t* p_;
  const uint8_t* end_;
  DecodedMessage out_;
};

DecodedMessage MessageSchema::Decode(const uint8_t* data, size_t size) const {
  return MessageDecoder(type_, data, size, leaves_.size()).Run(root_);
}

double DecodedMessage::NumberAt(const MessageSchema::LeafRef& ref, size_t i) const {
  const auto& v = numbers_.at(ref.leaf);
  if (i >= v.size()) {
    throw MessageError(fmt::format("element {} asked, the message has {}", i, v.size()));
  }
  return v[i];
}

double DecodedMessage::Number(const MessageSchema::LeafRef& ref) const {
  const auto& v = numbers_.at(ref.leaf);
  if (ref.index >= 0) return NumberAt(ref, ref.index);
  if (v.size() != 1) {
    throw MessageError(
        fmt::format("a field holds {} values where one was expected (an array: "
                    "name an element, e.g. 'a[0]')",
                    v.size()));
  }
  return v[0];
}

const std::string& DecodedMessage::Text(const MessageSchema::LeafRef& ref) const {
  const auto& v = texts_.at(ref.leaf);
  const size_t i = ref.index >= 0 ? ref.index : 0;
  if (i >= v.size() || (ref.index < 0 && v.size() != 1)) {
    throw MessageError(fmt::format("a text field holds {} values", v.size()));
  }
  return v[i];
}

size_t DecodedMessage::Count(const MessageSchema::LeafRef& ref) const {
  return ref.leaf >= 0 && static_cast<size_t>(ref.leaf) < numbers_.size()
             ? std::max(numbers_[ref.leaf].size(), texts_[ref.leaf].size())
             : 0;
}

}  // namespace swarmfuse::rosbag_io
