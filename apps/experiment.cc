#include "apps/experiment.h"

#include <fmt/format.h>
#include <fmt/os.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <system_error>
#include <thread>
#include <tuple>

#include "io/yaml_field.h"
#include "sim/faults.h"
#include "sim/scenario.h"
#include "sim/simulator.h"

namespace swarmfuse::apps {
namespace fs = std::filesystem;
using marginalization::MarginalizationStrategy;

namespace {

const std::vector<std::string>& ExperimentKeys() {
  static const std::vector<std::string> keys = {
      "scenarios",     "seeds",      "windows",
      "pruning",       "strategies", "settle_s",
      "timeseries_hz", "faults",     "recovery_threshold_m"};
  return keys;
}

// An axis: a list (or a single scalar) of distinct values, each read by
// `parse(field)`.
template <typename T, typename Parse>
std::vector<T> ReadAxis(const io::YamlField& root, const std::string& key, std::vector<T> fallback,
                        Parse parse) {
  if (!root.Has(key)) return fallback;
  const io::YamlField node = root[key];
  std::vector<io::YamlField> items;
  if (node.IsSequence()) {
    for (size_t i = 0; i < node.size(); ++i) items.push_back(node[i]);
  } else if (node.IsScalar()) {
    items.push_back(node);
  } else {
    node.Fail("expected a list");
  }
  if (items.empty()) node.Fail("needs at least one value");
  std::vector<T> out;
  for (const io::YamlField& item : items) {
    if (!item.IsScalar()) item.Fail("expected a scalar");
    T v = parse(item);
    if (std::find(out.begin(), out.end(), v) != out.end()) {
      item.Fail(fmt::format("'{}' is listed twice", item.Text()));
    }
    out.push_back(v);
  }
  return out;
}

// A number ≥ min (> min when `strict`).
double ReadNumber(const io::YamlField& root, const std::string& key, double fallback, double min,
                  bool strict) {
  if (!root.Has(key)) return fallback;
  const double v = root[key].Double();
  if (v < min || (strict && v == min)) {
    root[key].Fail(fmt::format("must be {} {}, got {}", strict ? ">" : "≥", min, root[key].Text()));
  }
  return v;
}

// The grid sets these; the same field in the estimator block would be
// silently overridden, so it is an error instead.
void RejectAxisFields(const io::YamlField& root) {
  const std::tuple<const char*, const char*, const char*> axes[] = {
      {"keyframes", "window_size", "windows"},
      {"pruning", "enabled", "pruning"},
      {"marginalization", "strategy", "strategies"}};
  for (const auto& [group, field, axis] : axes) {
    const io::YamlField f = root["estimator"][group];
    if (f.Has(field)) {
      f[field].Fail(fmt::format("set by the grid; list the values under '{}'", axis));
    }
  }
}

std::string SanitizeId(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-') ? c : '_';
  return out;
}

// A fault's drone must be in every scenario, and a link fault needs the
// link model: found now, not after hours of runs.
void CheckFaults(const ExperimentConfig& c, const io::YamlField& faults) {
  for (size_t i = 1; i < c.faults.size(); ++i) {
    const sim::FaultOptions& o = c.faults[i].options;
    const io::YamlField entry = faults[i - 1];
    for (const auto& [drone, field] :
         {std::make_pair(o.lost_drone, "lost_drone"), std::make_pair(o.vio_drone, "vio_drone")}) {
      for (const ExperimentScenario& sc : c.scenarios) {
        if (!drone || std::count(sc.drones.begin(), sc.drones.end(), *drone)) continue;
        entry[field].Fail(fmt::format("scenario '{}' has no drone {}", sc.name, *drone));
      }
    }
    try {
      WithNetworkFaults(c.base, c.faults[i]);
    } catch (const ConfigError& e) {
      entry.Fail(e.what());
    }
  }
}

// One entry of the scenarios axis: a built-in name or a scenario file
// (relative to base_dir), loaded to learn its name and drones.
ExperimentScenario ReadScenarioEntry(const io::YamlField& n, const fs::path& base_dir,
                                     std::set<std::string>* names) {
  const std::string s = n.String();
  const auto& builtins = sim::BuiltinScenarioNames();
  ExperimentScenario sc;
  sc.source = s;
  if (std::find(builtins.begin(), builtins.end(), s) == builtins.end()) {
    fs::path p(s);
    if (p.is_relative()) p = base_dir / p;
    // The error_code form: a name too long for the file system is an answer
    // here, not a std::filesystem_error (found by fuzz_experiment_config).
    std::error_code ec;
    if (!fs::exists(p, ec)) {
      std::string list;
      for (const auto& b : builtins) list += (list.empty() ? "" : ", ") + b;
      n.Fail(fmt::format(
          "'{}' is neither a built-in scenario ({}) nor a file (relative paths are from {}){}", s,
          list, base_dir.string(), ec ? ": " + ec.message() : ""));
    }
    sc.source = p.lexically_normal().string();
  }
  try {
    const sim::Scenario scenario = sim::LoadScenario(sc.source);
    sc.name = scenario.name;
    for (const sim::DronePlan& d : scenario.drones) sc.drones.push_back(d.id);
    if (scenario.formation) sc.drones = scenario.formation->drones;
  } catch (const std::exception& e) {
    n.Fail(e.what());
  }
  // Equal sources have equal names: this catches them too.
  if (!names->insert(sc.name).second) n.Fail(fmt::format("a second scenario named '{}'", sc.name));
  return sc;
}

// The scenarios, seeds, windows, pruning and strategies axes, and the
// experiment's own numbers.
void ReadGrid(const io::YamlField& root, const fs::path& base_dir, ExperimentConfig* c) {
  if (!root.Has("scenarios")) {
    root["scenarios"].Fail("missing (a list of built-in names or scenario YAML files)");
  }
  std::set<std::string> names;
  c->scenarios = ReadAxis<ExperimentScenario>(root, "scenarios", {}, [&](const io::YamlField& n) {
    return ReadScenarioEntry(n, base_dir, &names);
  });
  c->seeds = ReadAxis<uint64_t>(root, "seeds", c->seeds, [](const io::YamlField& n) {
    uint64_t v = 0;
    n.Read(&v);
    return v;
  });
  c->windows = ReadAxis<int>(root, "windows", c->windows, [](const io::YamlField& n) {
    int w = 0;
    n.Read(&w);
    if (w < 2) n.Fail("a window needs ≥ 2 keyframes");
    return w;
  });
  c->pruning =
      ReadAxis<bool>(root, "pruning", c->pruning, [](const io::YamlField& n) { return n.Bool(); });
  c->strategies = ReadAxis<MarginalizationStrategy>(
      root, "strategies", c->strategies, [](const io::YamlField& n) {
        try {
          return marginalization::ParseMarginalizationStrategy(n.String());
        } catch (const std::invalid_argument& e) {
          n.Fail(e.what());
        }
      });
  c->eval.settle_s = ReadNumber(root, "settle_s", c->eval.settle_s, 0.0, false);
  c->timeseries_hz = ReadNumber(root, "timeseries_hz", c->timeseries_hz, 0.0, true);
  c->recovery_threshold_m =
      ReadNumber(root, "recovery_threshold_m", c->recovery_threshold_m, 0.0, true);
}

}  // namespace

ExperimentConfig ParseExperimentConfig(const std::string& yaml_text, const std::string& filename,
                                       const fs::path& base_dir) {
  try {
    const io::YamlDocument doc = io::YamlDocument::Parse(yaml_text, filename);
    const io::YamlField root = doc.root();
    if (doc.empty() || !root.IsMap()) root.Fail("an experiment file must be a mapping of fields");
    std::vector<std::string> known = ExperimentKeys();
    known.insert(known.end(), RunConfigFields().begin(), RunConfigFields().end());
    root.ExpectMap(known);
    ExperimentConfig c;
    // The base run options first: a preset or estimator block sets the
    // default window size.
    RejectAxisFields(root);
    c.base = ReadRunConfig(root, RunConfig{});
    if (c.base.method != "swarmfuse" && c.base.method != "paper") {
      root["preset"].Fail(
          fmt::format("method '{}' has no sliding window to sweep (use proposed, paper, no_uwb or "
                      "no_detection)",
                      c.base.method));
    }
    if (c.base.oracle.any()) {
      root["oracle"].Fail(
          "an experiment gives its estimators no ground truth (rows would be "
          "unmarked); run them with `swarmfuse run` instead");
    }
    c.windows = {c.base.estimator.keyframes.window_size};
    ReadGrid(root, base_dir, &c);
    c.faults = ParseFaults(root["faults"]);
    CheckFaults(c, root["faults"]);
    return c;
  } catch (const io::YamlError& e) {
    throw ConfigError(e.what());
  }
}

ExperimentConfig LoadExperimentConfig(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path.string() + ": cannot open experiment file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseExperimentConfig(ss.str(), path.string(), path.parent_path());
}

std::vector<ExperimentCell> ExpandGrid(const ExperimentConfig& config) {
  std::vector<ExperimentCell> cells;
  for (size_t s = 0; s < config.scenarios.size(); ++s) {
    for (uint64_t seed : config.seeds) {
      for (int w : config.windows) {
        for (MarginalizationStrategy st : config.strategies) {
          for (bool p : config.pruning) {
            for (size_t f = 0; f < config.faults.size(); ++f) {
              cells.push_back({s, seed, w, p, st, f});
            }
          }
        }
      }
    }
  }
  return cells;
}

std::string RunId(const ExperimentConfig& config, const ExperimentCell& cell) {
  std::string id = fmt::format("{}_s{}_w{}_{}_{}", config.scenarios.at(cell.scenario).name,
                               cell.seed, cell.window, marginalization::ToString(cell.strategy),
                               cell.pruning ? "pruned" : "unpruned");
  if (cell.fault > 0) id += "_" + config.faults.at(cell.fault).name;
  return SanitizeId(id);
}

RunConfig CellRunConfig(const ExperimentConfig& config, const ExperimentCell& cell,
                        bool single_threaded) {
  RunConfig c = config.base;
  c.estimator.keyframes.window_size = cell.window;
  c.estimator.pruning.enabled = cell.pruning;
  c.estimator.marginalization.strategy = cell.strategy;
  // Runs of one seed share their losses (a paired comparison); seeds differ.
  c.comm_seed = config.base.comm_seed * 1000003ULL + cell.seed;
  if (single_threaded) {
    c.threads = 1;
    c.estimator.solver.num_threads = 1;
  }
  return WithNetworkFaults(c, config.faults.at(cell.fault));
}

}  // namespace swarmfuse::apps
