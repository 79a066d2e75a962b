#include "apps/fault_config.h"

#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace swarmfuse::apps {
namespace {

// A number in [min, max].
double Number(const io::YamlField& f, double min, double max) {
  const double v = f.Double();
  if (!(v >= min && v <= max)) {
    f.Fail(fmt::format("must be in [{:g}, {:g}], got {}", min, max, f.Text()));
  }
  return v;
}

DroneId Drone(const io::YamlField& f) {
  const double v = Number(f, 0, 1e6);
  if (v != std::floor(v)) f.Fail("expected a drone id");
  return static_cast<DroneId>(v);
}

// One entry of the list, field by field.
ExperimentFault ReadFault(const io::YamlField& entry) {
  if (!entry.IsMap()) entry.Fail("expected a mapping");
  ExperimentFault f;
  sim::FaultOptions& o = f.options;
  using Setter = std::function<void(const io::YamlField&)>;
  const std::map<std::string, Setter> fields = {
      {"name", [&](const io::YamlField& n) { f.name = n.String(); }},
      {"loss", [&](const io::YamlField& n) { o.loss_rate = Number(n, 0, 1); }},
      {"duplicates", [&](const io::YamlField& n) { o.duplicate_rate = Number(n, 0, 1); }},
      {"reorder", [&](const io::YamlField& n) { o.reorder_rate = Number(n, 0, 1); }},
      {"reorder_delay_ms", [&](const io::YamlField& n) { o.reorder_delay_ms = Number(n, 0, 1e6); }},
      {"lost_drone", [&](const io::YamlField& n) { o.lost_drone = Drone(n); }},
      {"lost_at_s", [&](const io::YamlField& n) { o.lost_at_s = Number(n, 0, 1e6); }},
      {"back_after_s", [&](const io::YamlField& n) { o.back_after_s = Number(n, 0, 1e6); }},
      {"uwb_outliers", [&](const io::YamlField& n) { o.uwb_outlier_rate = Number(n, 0, 1); }},
      {"false_positives", [&](const io::YamlField& n) { o.false_positive_rate = Number(n, 0, 1); }},
      {"clock_offset_ms", [&](const io::YamlField& n) { o.clock_offset_ms = Number(n, 0, 1e4); }},
      {"vio_drone", [&](const io::YamlField& n) { o.vio_drone = Drone(n); }},
      {"vio_jump_m", [&](const io::YamlField& n) { o.vio_jump_m = Number(n, -1e3, 1e3); }},
      {"vio_reset", [&](const io::YamlField& n) { o.vio_reset = n.Bool(); }},
      {"fault_at_s", [&](const io::YamlField& n) { o.fault_at_s = Number(n, 0, 1e6); }},
  };
  std::vector<std::string> known;
  for (const auto& [k, unused] : fields) known.push_back(k);
  entry.ExpectMap(known);
  for (const auto& [key, value] : entry.Entries()) {
    if (!value.IsScalar()) value.Fail("expected a scalar");
    fields.at(key.Text())(value);
  }
  if (o.back_after_s > 0 && !o.lost_drone) entry["back_after_s"].Fail("needs lost_drone");
  if ((o.vio_jump_m != 0 || o.vio_reset) != o.vio_drone.has_value()) {
    entry.Fail("vio_drone goes with vio_jump_m or vio_reset");
  }
  if (!o.Any()) entry.Fail("sets no fault");
  if (f.name.empty()) f.name = o.Describe();
  return f;
}

}  // namespace

std::vector<ExperimentFault> ParseFaults(const io::YamlField& node) {
  std::vector<ExperimentFault> out = {{"clean", {}}};
  if (!node.present()) return out;
  if (!node.IsSequence()) node.Fail("expected a list of fault settings");
  std::set<std::string> names = {"clean"};
  for (size_t i = 0; i < node.size(); ++i) {
    ExperimentFault f = ReadFault(node[i]);
    if (!names.insert(f.name).second) {
      node[i].Fail(fmt::format("a second fault named '{}'", f.name));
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
