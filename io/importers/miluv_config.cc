#include "io/importers/miluv_config.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <regex>
#include <sstream>

#include "io/csv_reader.h"
#include "io/log_error.h"
#include "io/log_format.h"

namespace swarmfuse::importers::miluv {
namespace {

namespace fs = std::filesystem;

int YamlLine(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

// "[0.13189, -0.17245, -0.05249]" → vector.
bool ParseVector(const std::string& s, Eigen::Vector3d& v) {
  std::string t;
  for (char c : s) t += (c == '[' || c == ']' || c == ',') ? ' ' : c;
  std::istringstream in(t);
  in >> v.x() >> v.y() >> v.z();
  std::string rest;
  return !in.fail() && !(in >> rest) && v.allFinite();
}

// A map key's text; a list or map used as a key (`? [a]`) is an error naming
// the file and line (found by fuzz_import_miluv).
std::string KeyText(const YAML::Node& key, const std::string& file, const std::string& field) {
  if (!key.IsScalar()) {
    throw io::LogError({file, YamlLine(key), field, "expected a name or number as the key"});
  }
  return key.as<std::string>();
}

// The file's YAML; a syntax error is an io::LogError at its line.
YAML::Node LoadYaml(const std::string& file) {
  try {
    return YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw io::LogError({file, e.mark.line >= 0 ? e.mark.line + 1 : 0, "", e.msg});
  }
}

}  // namespace

std::optional<DroneId> DroneIdFromName(const std::string& name) {
  static const std::regex re("ifo0*([0-9]+)");
  std::smatch m;
  int id = 0;
  // A number too large for an id is not a drone name (found by fuzz_import_miluv).
  if (!std::regex_match(name, m, re) || !io::ParseInt(m[1].str(), id)) return std::nullopt;
  return static_cast<DroneId>(id);
}

TagConfig ReadTags(const fs::path& path) {
  const std::string file = path.string();
  if (!fs::exists(path)) throw io::LogError({file, 0, "", "tag file does not exist"});
  const YAML::Node root = LoadYaml(file);
  if (!root.IsMap()) throw io::LogError({file, 0, "", "expected a map of drone name → tags"});
  TagConfig c;
  for (const auto& drone : root) {
    const std::string name = KeyText(drone.first, file, "");
    const std::optional<DroneId> id = DroneIdFromName(name);
    if (!id) {
      throw io::LogError({file, YamlLine(drone.first), name, "expected a drone name like ifo001"});
    }
    if (!drone.second.IsMap()) {
      throw io::LogError({file, YamlLine(drone.second), name, "expected a map of tag id → arm"});
    }
    std::map<int, Eigen::Vector3d> by_tag;
    for (const auto& tag : drone.second) {
      const std::string tag_text = KeyText(tag.first, file, name);
      const std::string key = name + "." + tag_text;
      int tag_id;
      if (!io::ParseInt(tag_text, tag_id)) {
        throw io::LogError({file, YamlLine(tag.first), key, "tag id must be an integer"});
      }
      Eigen::Vector3d arm;
      if (!tag.second.IsScalar() || !ParseVector(tag.second.as<std::string>(), arm)) {
        throw io::LogError({file, YamlLine(tag.second), key, "expected a lever arm \"[x, y, z]\""});
      }
      // The log format bounds lever arms; refuse here, where the file and line are known.
      if (arm.cwiseAbs().maxCoeff() > io::kMaxLeverArmM) {
        throw io::LogError({file, YamlLine(tag.second), key,
                            fmt::format("lever arm component beyond ±{:g} m (a corrupt value?)",
                                        io::kMaxLeverArmM)});
      }
      if (c.tags.count(tag_id)) {
        throw io::LogError({file, YamlLine(tag.first), key, "tag id listed twice"});
      }
      by_tag[tag_id] = arm;
      c.tags[tag_id] = Tag{*id, 0};
    }
    int index = 0;
    for (const auto& [tag_id, arm] : by_tag) {
      c.tags[tag_id].antenna = index++;
      c.arms[*id].push_back(arm);
    }
    c.names[*id] = name;
  }
  return c;
}

std::set<int> ReadAnchorIds(const fs::path& path) {
  std::set<int> ids;
  if (!fs::exists(path)) return ids;
  const YAML::Node root = LoadYaml(path.string());
  if (!root.IsMap()) return ids;
  for (const auto& constellation : root) {
    if (!constellation.second.IsMap()) continue;
    for (const auto& anchor : constellation.second) {
      int id;
      if (anchor.first.IsScalar() && io::ParseInt(anchor.first.as<std::string>(), id)) {
        ids.insert(id);
      }
    }
  }
  return ids;
}

std::map<int, Eigen::Vector3d> ReadConstellation(const fs::path& path, const std::string& name) {
  std::map<int, Eigen::Vector3d> out;
  if (!fs::exists(path)) return out;
  const std::string file = path.string();
  const YAML::Node root = LoadYaml(file);
  const YAML::Node c = root.IsMap() ? root[name] : YAML::Node();
  if (!c || !c.IsMap()) {
    throw io::LogError({file, 0, name,
                        "no anchor constellation \"" + name +
                            "\" (import with --anchor-constellation NAME, or --no-anchors)"});
  }
  for (const auto& a : c) {
    const std::string key = name + "." + KeyText(a.first, file, name);
    int id;
    Eigen::Vector3d p;
    if (!io::ParseInt(a.first.as<std::string>(), id)) {
      throw io::LogError({file, YamlLine(a.first), key, "anchor id must be an integer"});
    }
    if (!a.second.IsScalar() || !ParseVector(a.second.as<std::string>(), p) ||
        p.cwiseAbs().maxCoeff() > io::kMaxLeverArmM) {
      throw io::LogError(
          {file, YamlLine(a.second), key,
           fmt::format("expected a position \"[x, y, z]\" within ±{:g} m", io::kMaxLeverArmM)});
    }
    out[id] = p;
  }
  return out;
}

}  // namespace swarmfuse::importers::miluv
