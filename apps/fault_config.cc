#include "apps/fault_config.h"

#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <map>
#include <set>

namespace swarmfuse::apps {
namespace {

[[noreturn]] void Fail(const std::string& file, const YAML::Node& n, const std::string& msg) {
  throw ConfigError(fmt::format("{}:{}: {}", file, n.Mark().line + 1, msg));
}

// One entry of the list, field by field.
class FaultReader {
 public:
  FaultReader(const YAML::Node& node, std::string path, const std::string& file)
      : node_(node), path_(std::move(path)), file_(file) {}

  double Number(const YAML::Node& n, const std::string& key, double min, double max) {
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      Fail(file_, n,
           fmt::format("field '{}.{}': cannot read '{}' as a number", path_, key,
                       n.IsScalar() ? n.Scalar() : "<non-scalar>"));
    }
    if (!(v >= min && v <= max)) {
      Fail(file_, n,
           fmt::format("field '{}.{}': must be in [{:g}, {:g}], got {}", path_, key, min, max,
                       n.Scalar()));
    }
    return v;
  }
  DroneId Drone(const YAML::Node& n, const std::string& key) {
    const double v = Number(n, key, 0, 1e6);
    if (v != std::floor(v)) Fail(file_, n, fmt::format("field '{}.{}': a drone id", path_, key));
    return static_cast<DroneId>(v);
  }
  bool Bool(const YAML::Node& n, const std::string& key) {
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      Fail(file_, n, fmt::format("field '{}.{}': expected true or false", path_, key));
    }
  }

  ExperimentFault Read();

 private:
  YAML::Node node_;
  std::string path_;
  const std::string& file_;
};

ExperimentFault FaultReader::Read() {
  if (!node_.IsMap()) Fail(file_, node_, fmt::format("field '{}': expected a mapping", path_));
  ExperimentFault f;
  sim::FaultOptions& o = f.options;
  using Setter = std::function<void(const YAML::Node&, const std::string&)>;
  const std::map<std::string, Setter> fields = {
      {"name", [&](const YAML::Node& n, const std::string&) { f.name = n.Scalar(); }},
      {"loss",
       [&](const YAML::Node& n, const std::string& k) { o.loss_rate = Number(n, k, 0, 1); }},
      {"duplicates",
       [&](const YAML::Node& n, const std::string& k) { o.duplicate_rate = Number(n, k, 0, 1); }},
      {"reorder",
       [&](const YAML::Node& n, const std::string& k) { o.reorder_rate = Number(n, k, 0, 1); }},
      {"reorder_delay_ms",
       [&](const YAML::Node& n, const std::string& k) {
         o.reorder_delay_ms = Number(n, k, 0, 1e6);
       }},
      {"lost_drone",
       [&](const YAML::Node& n, const std::string& k) { o.lost_drone = Drone(n, k); }},
      {"lost_at_s",
       [&](const YAML::Node& n, const std::string& k) { o.lost_at_s = Number(n, k, 0, 1e6); }},
      {"back_after_s",
       [&](const YAML::Node& n, const std::string& k) { o.back_after_s = Number(n, k, 0, 1e6); }},
      {"uwb_outliers",
       [&](const YAML::Node& n, const std::string& k) { o.uwb_outlier_rate = Number(n, k, 0, 1); }},
      {"false_positives",
       [&](const YAML::Node& n, const std::string& k) {
         o.false_positive_rate = Number(n, k, 0, 1);
       }},
      {"clock_offset_ms", [&](const YAML::Node& n,
                              const std::string& k) { o.clock_offset_ms = Number(n, k, 0, 1e4); }},
      {"vio_drone", [&](const YAML::Node& n, const std::string& k) { o.vio_drone = Drone(n, k); }},
      {"vio_jump_m",
       [&](const YAML::Node& n, const std::string& k) { o.vio_jump_m = Number(n, k, -1e3, 1e3); }},
      {"vio_reset", [&](const YAML::Node& n, const std::string& k) { o.vio_reset = Bool(n, k); }},
      {"fault_at_s",
       [&](const YAML::Node& n, const std::string& k) { o.fault_at_s = Number(n, k, 0, 1e6); }},
  };
  for (const auto& kv : node_) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "<non-scalar>";
    const auto it = fields.find(key);
    if (it == fields.end()) {
      std::string known;
      for (const auto& [k, unused] : fields) known += (known.empty() ? "" : ", ") + k;
      Fail(file_, kv.first, fmt::format("unknown field '{}.{}' (known: {})", path_, key, known));
    }
    if (!kv.second.IsScalar()) {
      Fail(file_, kv.second, fmt::format("field '{}.{}': expected a scalar", path_, key));
    }
    it->second(kv.second, key);
  }
  if (o.back_after_s > 0 && !o.lost_drone) {
    Fail(file_, node_, fmt::format("field '{}.back_after_s': needs lost_drone", path_));
  }
  if ((o.vio_jump_m != 0 || o.vio_reset) != o.vio_drone.has_value()) {
    Fail(file_, node_,
         fmt::format("field '{}': vio_drone goes with vio_jump_m or vio_reset", path_));
  }
  if (!o.Any()) Fail(file_, node_, fmt::format("field '{}': sets no fault", path_));
  if (f.name.empty()) f.name = o.Describe();
  return f;
}

}  // namespace

std::vector<ExperimentFault> ParseFaults(const YAML::Node& node, const std::string& file) {
  std::vector<ExperimentFault> out = {{"clean", {}}};
  if (!node) return out;
  if (!node.IsSequence()) Fail(file, node, "field 'faults': expected a list of fault settings");
  std::set<std::string> names = {"clean"};
  for (size_t i = 0; i < node.size(); ++i) {
    const std::string path = fmt::format("faults[{}]", i);
    ExperimentFault f = FaultReader(node[i], path, file).Read();
    if (!names.insert(f.name).second) {
      Fail(file, node[i], fmt::format("field '{}': a second fault named '{}'", path, f.name));
    }
    out.push_back(std::move(f));
  }
  return out;
}

RunConfig WithNetworkFaults(RunConfig config, const ExperimentFault& fault) {
  const sim::FaultOptions& o = fault.options;
  const bool network = o.loss_rate || o.duplicate_rate > 0 || o.reorder_rate > 0;
  if (!network) return config;
  if (!config.use_comm_model) {
    throw ConfigError(
        fmt::format("fault '{}' acts on the link model, which comm.enabled: false "
                    "turns off",
                    fault.name));
  }
  std::vector<sim::LinkOptions*> links = {&config.comm.link};
  for (auto& [key, link] : config.comm.per_link) links.push_back(&link);
  for (sim::LinkOptions* l : links) {
    if (o.loss_rate) l->loss_rate = *o.loss_rate;
    l->duplicate_rate = o.duplicate_rate;
    l->reorder_rate = o.reorder_rate;
    l->reorder_delay_ms = o.reorder_delay_ms;
  }
  return config;
}

}  // namespace swarmfuse::apps
