#include "io/rosbag/bag_config.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "io/log_error.h"
#include "io/meta_yaml.h"

namespace swarmfuse::rosbag_io {
namespace {

namespace fs = std::filesystem;

int LineOf(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

class ConfigParser {
 public:
  ConfigParser(std::string file, fs::path base) : file_(std::move(file)), base_(std::move(base)) {}

  [[noreturn]] void Fail(const YAML::Node& at, const std::string& key, const std::string& msg) {
    throw io::LogError({file_, LineOf(at), key, msg});
  }

  BagConfig Parse(const YAML::Node& root) {
    if (!root.IsMap())
      Fail(root, "", "expected a mapping with vio, groundtruth, ranges, detections");
    BagConfig c;
    std::set<std::string> seen;
    for (const auto& kv : root) {
      const std::string key = kv.first.Scalar();
      if (!seen.insert(key).second) Fail(kv.first, key, "key given twice");
      if (key == "keep_stamps") {
        c.keep_stamps = Bool(kv.second, key);
      } else if (key == "meta") {
        c.meta = Meta(kv.second, key);
      } else if (auto s = StreamOf(key)) {
        Topics(kv.second, key, *s, c.topics);
      } else {
        Fail(kv.first, key,
             "unknown key (known: vio, groundtruth, ranges, detections, meta, keep_stamps)");
      }
    }
    if (std::none_of(c.topics.begin(), c.topics.end(),
                     [](const TopicEntry& t) { return t.stream == Stream::kVio; })) {
      Fail(root, "vio", "at least one VIO topic is needed (every drone of a log has VIO)");
    }
    return c;
  }

 private:
  static std::optional<Stream> StreamOf(const std::string& key) {
    for (Stream s : {Stream::kVio, Stream::kGroundTruth, Stream::kRange, Stream::kDetection}) {
      if (key == StreamKey(s)) return s;
    }
    return std::nullopt;
  }

  bool Bool(const YAML::Node& n, const std::string& key) {
    if (n.IsScalar() && (n.Scalar() == "true" || n.Scalar() == "false")) {
      return n.Scalar() == "true";
    }
    Fail(n, key, "expected true or false");
  }

  LogMeta Meta(const YAML::Node& n, const std::string& key) {
    if (!n.IsScalar()) Fail(n, key, "expected the path of a meta.yaml (docs/log-format.md)");
    const fs::path path =
        fs::path(n.Scalar()).is_absolute() ? fs::path(n.Scalar()) : base_ / n.Scalar();
    std::ifstream in(path);
    if (!in) Fail(n, key, fmt::format("cannot read {}", path.string()));
    std::stringstream text;
    text << in.rdbuf();
    io::IssueSink sink = io::IssueSink::Throwing();
    try {
      auto meta = io::ParseMetaYaml(text.str(), sink);
      if (!meta) Fail(n, key, fmt::format("{} is not a usable meta.yaml", path.string()));
      return *meta;
    } catch (const io::LogError& e) {
      io::LogIssue issue = e.issue();
      issue.file = path.string();
      throw io::LogError(issue);
    }
  }

  void Topics(const YAML::Node& n, const std::string& key, Stream s, std::vector<TopicEntry>& out) {
    if (!n.IsSequence()) Fail(n, key, "expected a list of topic entries");
    for (size_t i = 0; i < n.size(); ++i) {
      out.push_back(Entry(n[i], fmt::format("{}[{}]", key, i), s));
    }
  }

  TopicEntry Entry(const YAML::Node& n, const std::string& key, Stream s) {
    if (!n.IsMap()) Fail(n, key, "expected a mapping with at least 'topic'");
    TopicEntry e;
    e.stream = s;
    e.where = fmt::format("{}:{}: {}", file_, LineOf(n), key);
    std::set<std::string> seen;
    for (const auto& kv : n) {
      const std::string k = kv.first.Scalar();
      const std::string path = key + "." + k;
      if (!seen.insert(k).second) Fail(kv.first, path, "key given twice");
      if (!kv.second.IsScalar()) Fail(kv.second, path, "expected a number or a field path");
      const std::string v = kv.second.Scalar();
      if (k == "topic") {
        e.topic = v;
      } else if (k == "twist_frame" && s == Stream::kVio) {
        if (v != "child" && v != "parent") Fail(kv.second, path, "expected child or parent");
        e.twist_in_child = v == "child";
      } else {
        e.roles[k] = Role(kv.second, path, s, k);
      }
    }
    if (e.topic.empty()) Fail(n, key + ".topic", "missing: the topic name");
    return e;
  }

  RoleSource Role(const YAML::Node& n, const std::string& path, Stream s, const std::string& k) {
    const auto& roles = RolesOf(s);
    if (std::none_of(roles.begin(), roles.end(), [&](const RoleInfo& r) { return k == r.name; })) {
      std::string known = "topic";
      if (s == Stream::kVio) known += ", twist_frame";
      for (const RoleInfo& r : roles) known += std::string(", ") + r.name;
      Fail(n, path, fmt::format("unknown key (known: {})", known));
    }
    RoleSource r;
    const std::string v = n.Scalar();
    char* end = nullptr;
    const double d = std::strtod(v.c_str(), &end);
    if (!v.empty() && end && *end == '\0') {
      if (!std::isfinite(d)) Fail(n, path, "expected a finite number");
      r.constant = d;
    } else if (v.empty()) {
      Fail(n, path, "expected a number or a field path");
    } else {
      r.path = v;
    }
    return r;
  }

  std::string file_;
  fs::path base_;
};

}  // namespace

const char* StreamKey(Stream s) {
  switch (s) {
    case Stream::kVio:
      return "vio";
    case Stream::kGroundTruth:
      return "groundtruth";
    case Stream::kRange:
      return "ranges";
    case Stream::kDetection:
      return "detections";
  }
  return "?";
}

const std::vector<RoleInfo>& RolesOf(Stream s) {
  static const std::vector<RoleInfo> vio = {
      {"drone", true}, {"stamp", true}, {"x", true},  {"y", true},   {"z", true},   {"qx", true},
      {"qy", true},    {"qz", true},    {"qw", true}, {"vx", false}, {"vy", false}, {"vz", false}};
  static const std::vector<RoleInfo> gt = {{"drone", true}, {"stamp", true}, {"x", true},
                                           {"y", true},     {"z", true},     {"qx", true},
                                           {"qy", true},    {"qz", true},    {"qw", true}};
  static const std::vector<RoleInfo> range = {
      {"from", true},       {"to", true},         {"stamp", true},      {"range", true},
      {"std", false},       {"min_range", false}, {"max_range", false}, {"from_antenna", false},
      {"to_antenna", false}};
  static const std::vector<RoleInfo> det = {
      {"observer", true}, {"target", true}, {"stamp", true},         {"x", true},
      {"y", true},        {"z", true},      {"sigma_depth_m", true}, {"sigma_bearing_rad", true}};
  switch (s) {
    case Stream::kVio:
      return vio;
    case Stream::kGroundTruth:
      return gt;
    case Stream::kRange:
      return range;
    case Stream::kDetection:
      return det;
  }
  return vio;
}

std::map<std::string, std::string> DefaultPaths(Stream s, const std::string& type) {
  auto pose = [](const std::string& p, const std::string& q) {
    return std::map<std::string, std::string>{{"x", p + ".x"},  {"y", p + ".y"},  {"z", p + ".z"},
                                              {"qx", q + ".x"}, {"qy", q + ".y"}, {"qz", q + ".z"},
                                              {"qw", q + ".w"}};
  };
  std::map<std::string, std::string> m;
  if (s == Stream::kVio || s == Stream::kGroundTruth) {
    if (type == "nav_msgs/Odometry" || type == "geometry_msgs/PoseWithCovarianceStamped") {
      m = pose("pose.pose.position", "pose.pose.orientation");
      if (type == "nav_msgs/Odometry" && s == Stream::kVio) {
        m["vx"] = "twist.twist.linear.x";
        m["vy"] = "twist.twist.linear.y";
        m["vz"] = "twist.twist.linear.z";
      }
    } else if (type == "geometry_msgs/PoseStamped") {
      m = pose("pose.position", "pose.orientation");
    } else if (type == "geometry_msgs/TransformStamped") {
      m = pose("transform.translation", "transform.rotation");
    }
  } else if (s == Stream::kRange && type == "sensor_msgs/Range") {
    m = {{"range", "range"}, {"min_range", "min_range"}, {"max_range", "max_range"}};
  } else if (s == Stream::kDetection && type == "geometry_msgs/PointStamped") {
    m = {{"x", "point.x"}, {"y", "point.y"}, {"z", "point.z"}};
  }
  return m;
}

BagConfig ParseBagConfig(const std::string& text, const std::string& file_name,
                         const std::filesystem::path& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw io::LogError({file_name, e.mark.line >= 0 ? e.mark.line + 1 : 0, "", e.msg});
  }
  return ConfigParser(file_name, base_dir).Parse(root);
}

BagConfig ReadBagConfig(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw io::LogError({file.string(), 0, "", "cannot read the topics file"});
  std::stringstream text;
  text << in.rdbuf();
  return ParseBagConfig(text.str(), file.string(), file.parent_path());
}

}  // namespace swarmfuse::rosbag_io
