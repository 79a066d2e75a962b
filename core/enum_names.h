// Names of enum values, for configuration files and messages.
//
// Each enum has one table of {value, name} rows; its first row for a value
// gives the value's name, later rows are accepted aliases. Reading a name
// ignores case. Every enum read from a file goes through here, so all of
// them accept and report names the same way.
#ifndef SWARMFUSE_CORE_ENUM_NAMES_H_
#define SWARMFUSE_CORE_ENUM_NAMES_H_

#include <cctype>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace swarmfuse {

template <typename E>
struct EnumName {
  E value;
  const char* name;
};

namespace internal {

inline bool EqualsIgnoringCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i]))) {
      return false;
    }
  }
  return true;
}

}  // namespace internal

// The name of `value` ("unknown" if the table has none).
template <typename E, size_t N>
std::string EnumToName(const EnumName<E> (&table)[N], E value) {
  for (const auto& row : table) {
    if (row.value == value) return row.name;
  }
  return "unknown";
}

// "a, b, c": every name and alias, in table order.
template <typename E, size_t N>
std::string EnumNameList(const EnumName<E> (&table)[N]) {
  std::string out;
  for (const auto& row : table) out += (out.empty() ? "" : ", ") + std::string(row.name);
  return out;
}

// The value named `name`, case-insensitively; nullopt if none.
template <typename E, size_t N>
std::optional<E> EnumFromName(const EnumName<E> (&table)[N], std::string_view name) {
  for (const auto& row : table) {
    if (internal::EqualsIgnoringCase(row.name, name)) return row.value;
  }
  return std::nullopt;
}

// As EnumFromName, but throws std::invalid_argument naming the bad value and
// the valid ones: `unknown <what> "x" (expected one of: a, b)`. Config readers
// catch it and prefix file, line and field.
template <typename E, size_t N>
E ParseEnum(const EnumName<E> (&table)[N], std::string_view name, const char* what) {
  if (auto v = EnumFromName(table, name)) return *v;
  throw std::invalid_argument("unknown " + std::string(what) + " \"" + std::string(name) +
                              "\" (expected one of: " + EnumNameList(table) + ")");
}

}  // namespace swarmfuse

#endif  // SWARMFUSE_CORE_ENUM_NAMES_H_
