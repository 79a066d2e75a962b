#include "apps/experiment.h"

#include <fmt/format.h>
#include <fmt/os.h>
#include <yaml-cpp/yaml.h>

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

#include "io/atomic_file.h"
#include "io/csv_reader.h"
#include "sim/faults.h"
#include "sim/scenario.h"
#include "sim/simulator.h"

namespace swarmfuse::apps {
namespace fs = std::filesystem;
using marginalization::MarginalizationStrategy;

namespace {

// Top-level fields handed to ParseRunConfig, so that the estimator block has
// exactly the schema (and the error messages) of a run config.
const std::set<std::string>& RunConfigKeys() {
  static const std::set<std::string> keys = {"preset", "estimator", "comm", "threads",
                                             "prediction_hz"};
  return keys;
}
const std::set<std::string>& ExperimentKeys() {
  static const std::set<std::string> keys = {"scenarios",     "seeds",      "windows",
                                             "pruning",       "strategies", "settle_s",
                                             "timeseries_hz", "faults",     "recovery_threshold_m"};
  return keys;
}

[[noreturn]] void Fail(const std::string& file, const YAML::Node& n, const std::string& msg) {
  throw ConfigError(fmt::format("{}:{}: {}", file, n.Mark().line + 1, msg));
}

std::string ScalarText(const YAML::Node& n) {
  return n.IsScalar() ? n.Scalar() : std::string("<non-scalar>");
}

std::string Join(const std::set<std::string>& s) {
  std::string out;
  for (const auto& k : s) out += (out.empty() ? "" : ", ") + k;
  return out;
}

// The run-config part of the experiment file, for ParseRunConfig. Lines of
// the other top-level fields are blanked rather than removed, so that its
// error messages keep the experiment file's line numbers.
std::string RunConfigText(const std::string& text, const YAML::Node& root, std::string* label) {
  std::vector<std::pair<int, bool>> starts;  // (line, keep) of each top-level key
  for (const auto& kv : root) {
    starts.emplace_back(kv.first.Mark().line, RunConfigKeys().count(kv.first.Scalar()) > 0);
  }
  std::sort(starts.begin(), starts.end());
  bool block_style = true;
  for (size_t i = 0; i < starts.size(); ++i) {
    if (starts[i].first < 0 || (i > 0 && starts[i].first == starts[i - 1].first)) {
      block_style = false;
    }
  }
  if (!block_style) {
    // A flow-style top level ({a: 1, b: 2}): re-emit the kept fields; line
    // numbers then refer to the re-emitted text.
    YAML::Emitter e;
    e << YAML::BeginMap;
    for (const auto& kv : root) {
      if (!RunConfigKeys().count(kv.first.Scalar())) continue;
      e << YAML::Key << kv.first.Scalar() << YAML::Value << kv.second;
    }
    if (!root["estimator"])
      e << YAML::Key << "estimator" << YAML::Value << YAML::Node(YAML::NodeType::Map);
    e << YAML::EndMap;
    *label += " (estimator/comm block, re-emitted)";
    return e.c_str();
  }
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  for (size_t i = 0; i < starts.size(); ++i) {
    if (starts[i].second) continue;
    const size_t end = i + 1 < starts.size() ? starts[i + 1].first : lines.size();
    for (size_t l = starts[i].first; l < end && l < lines.size(); ++l) lines[l].clear();
  }
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  // ParseRunConfig rejects a config with other fields but no estimator block
  // ("file:0: expected a mapping", a bug in its MapReader::Child); an empty
  // block at the end keeps the line numbers.
  if (!root["estimator"] &&
      std::any_of(starts.begin(), starts.end(), [](const auto& s) { return s.second; })) {
    out += "estimator: {}\n";
  }
  return out;
}

// An axis: a list (or a single scalar) of distinct values, each read by
// `parse(node, field_path)`.
template <typename T, typename Parse>
std::vector<T> ReadAxis(const YAML::Node& root, const std::string& key, const std::string& file,
                        std::vector<T> fallback, Parse parse) {
  const YAML::Node& node = root[key];
  if (!node) return fallback;
  std::vector<YAML::Node> items;
  if (node.IsSequence()) {
    for (const auto& n : node) items.push_back(n);
  } else if (node.IsScalar()) {
    items.push_back(node);
  } else {
    Fail(file, node, fmt::format("field '{}': expected a list", key));
  }
  if (items.empty()) Fail(file, node, fmt::format("field '{}': needs at least one value", key));
  std::vector<T> out;
  for (size_t i = 0; i < items.size(); ++i) {
    const std::string path = node.IsSequence() ? fmt::format("{}[{}]", key, i) : key;
    if (!items[i].IsScalar()) {
      Fail(file, items[i], fmt::format("field '{}': expected a scalar", path));
    }
    T v = parse(items[i], path);
    if (std::find(out.begin(), out.end(), v) != out.end()) {
      Fail(file, items[i],
           fmt::format("field '{}': '{}' is listed twice", path, ScalarText(items[i])));
    }
    out.push_back(v);
  }
  return out;
}

// A number ≥ min (> min when `strict`).
double ReadNumber(const YAML::Node& root, const std::string& key, const std::string& file,
                  double fallback, double min, bool strict) {
  const YAML::Node& n = root[key];
  if (!n) return fallback;
  double v = 0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    Fail(file, n, fmt::format("field '{}': cannot read '{}' as a number", key, ScalarText(n)));
  }
  if (!std::isfinite(v) || v < min || (strict && v == min)) {
    Fail(file, n,
         fmt::format("field '{}': must be {} {}, got {}", key, strict ? ">" : "≥", min,
                     ScalarText(n)));
  }
  return v;
}

// The grid sets these; the same field in the estimator block would be
// silently overridden, so it is an error instead.
void RejectAxisFields(const YAML::Node& root, const std::string& file) {
  const YAML::Node& est = root["estimator"];
  if (!est || !est.IsMap()) return;
  const std::tuple<const char*, const char*, const char*> axes[] = {
      {"keyframes", "window_size", "windows"},
      {"pruning", "enabled", "pruning"},
      {"marginalization", "strategy", "strategies"}};
  for (const auto& [group, field, axis] : axes) {
    const YAML::Node& g = est[group];
    if (!g || !g.IsMap()) continue;
    const YAML::Node& f = g[field];
    if (f) {
      Fail(file, f,
           fmt::format("field 'estimator.{}.{}': set by the grid; list the values under '{}'",
                       group, field, axis));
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
void CheckFaults(const ExperimentConfig& c, const YAML::Node& faults, const std::string& file) {
  for (size_t i = 1; i < c.faults.size(); ++i) {
    const sim::FaultOptions& o = c.faults[i].options;
    for (const auto& [drone, field] :
         {std::make_pair(o.lost_drone, "lost_drone"), std::make_pair(o.vio_drone, "vio_drone")}) {
      for (const ExperimentScenario& sc : c.scenarios) {
        if (!drone || std::count(sc.drones.begin(), sc.drones.end(), *drone)) continue;
        Fail(file, faults[i - 1],
             fmt::format("field 'faults[{}].{}': scenario '{}' has no drone {}", i - 1, field,
                         sc.name, *drone));
      }
    }
    try {
      WithNetworkFaults(c.base, c.faults[i]);
    } catch (const ConfigError& e) {
      Fail(file, faults[i - 1], fmt::format("field 'faults[{}]': {}", i - 1, e.what()));
    }
  }
}

// One entry of the scenarios axis: a built-in name or a scenario file
// (relative to base_dir), loaded to learn its name and drones.
ExperimentScenario ReadScenarioEntry(const YAML::Node& n, const std::string& path,
                                     const std::string& filename, const fs::path& base_dir,
                                     std::set<std::string>* names) {
  const std::string s = n.Scalar();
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
      Fail(filename, n,
           fmt::format("field '{}': '{}' is neither a built-in scenario ({}) nor a file "
                       "(relative paths are from {}){}",
                       path, s, list, base_dir.string(), ec ? ": " + ec.message() : ""));
    }
    sc.source = p.lexically_normal().string();
  }
  try {
    const sim::Scenario scenario = sim::LoadScenario(sc.source);
    sc.name = scenario.name;
    for (const sim::DronePlan& d : scenario.drones) sc.drones.push_back(d.id);
    if (scenario.formation) sc.drones = scenario.formation->drones;
  } catch (const std::exception& e) {
    Fail(filename, n, fmt::format("field '{}': {}", path, e.what()));
  }
  // Equal sources have equal names: this catches them too.
  if (!names->insert(sc.name).second) {
    Fail(filename, n, fmt::format("field '{}': a second scenario named '{}'", path, sc.name));
  }
  return sc;
}

// The seeds, windows, pruning and strategies axes of the grid.
void ReadGridAxes(const YAML::Node& root, const std::string& filename, ExperimentConfig* c) {
  c->seeds = ReadAxis<uint64_t>(
      root, "seeds", filename, c->seeds, [&](const YAML::Node& n, const std::string& path) {
        const std::string& s = n.Scalar();
        if (s.empty() || s.size() > 19 || s.find_first_not_of("0123456789") != std::string::npos) {
          Fail(filename, n,
               fmt::format("field '{}': cannot read '{}' as a non-negative integer", path, s));
        }
        return static_cast<uint64_t>(std::stoull(s));
      });
  c->windows = ReadAxis<int>(
      root, "windows", filename, c->windows, [&](const YAML::Node& n, const std::string& path) {
        int w = 0;
        try {
          w = n.as<int>();
        } catch (const YAML::Exception&) {
          Fail(filename, n,
               fmt::format("field '{}': cannot read '{}' as an integer", path, n.Scalar()));
        }
        if (w < 2) Fail(filename, n, fmt::format("field '{}': a window needs ≥ 2 keyframes", path));
        return w;
      });
  c->pruning = ReadAxis<bool>(
      root, "pruning", filename, c->pruning, [&](const YAML::Node& n, const std::string& path) {
        try {
          return n.as<bool>();
        } catch (const YAML::Exception&) {
          Fail(filename, n,
               fmt::format("field '{}': cannot read '{}' as a boolean", path, n.Scalar()));
        }
      });
  c->strategies = ReadAxis<MarginalizationStrategy>(
      root, "strategies", filename, c->strategies,
      [&](const YAML::Node& n, const std::string& path) {
        try {
          return marginalization::ParseMarginalizationStrategy(n.Scalar());
        } catch (const std::exception& e) {
          Fail(filename, n, fmt::format("field '{}': {}", path, e.what()));
        }
      });
}

}  // namespace

ExperimentConfig ParseExperimentConfig(const std::string& yaml_text, const std::string& filename,
                                       const fs::path& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(fmt::format("{}:{}:{}: invalid YAML: {}", filename, e.mark.line + 1,
                                  e.mark.column + 1, e.msg));
  }
  if (!root || !root.IsMap()) {
    throw ConfigError(filename + ":1: an experiment file must be a mapping of fields");
  }
  std::set<std::string> known = ExperimentKeys();
  known.insert(RunConfigKeys().begin(), RunConfigKeys().end());
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    if (!known.count(key)) {
      Fail(filename, kv.first, fmt::format("unknown field '{}' (known: {})", key, Join(known)));
    }
  }
  const YAML::Node& const_root = root;  // lookups below must not insert keys
  ExperimentConfig c;

  // The base run options first: a preset or estimator block sets the
  // default window size.
  RejectAxisFields(const_root, filename);
  if (const YAML::Node& preset = const_root["preset"]) {
    // PresetConfig's own error has no line number.
    try {
      PresetConfig(ScalarText(preset));
    } catch (const ConfigError& e) {
      Fail(filename, preset, fmt::format("field 'preset': {}", e.what()));
    }
  }
  std::string label = filename;
  const std::string run_text = RunConfigText(yaml_text, const_root, &label);
  c.base = ParseRunConfig(run_text, label, RunConfig{});
  if (c.base.method != "swarmfuse" && c.base.method != "paper") {
    Fail(filename, const_root["preset"],
         fmt::format("field 'preset': method '{}' has no sliding window to sweep (use proposed, "
                     "paper, no_uwb or no_detection)",
                     c.base.method));
  }
  c.windows = {c.base.estimator.keyframes.window_size};

  if (!const_root["scenarios"]) {
    throw ConfigError(filename +
                      ":1: missing field 'scenarios' (a list of built-in names or "
                      "scenario YAML files)");
  }
  std::set<std::string> names;
  c.scenarios = ReadAxis<ExperimentScenario>(
      const_root, "scenarios", filename, {}, [&](const YAML::Node& n, const std::string& path) {
        return ReadScenarioEntry(n, path, filename, base_dir, &names);
      });
  ReadGridAxes(const_root, filename, &c);
  c.eval.settle_s = ReadNumber(const_root, "settle_s", filename, c.eval.settle_s, 0.0, false);
  c.timeseries_hz = ReadNumber(const_root, "timeseries_hz", filename, c.timeseries_hz, 0.0, true);
  c.recovery_threshold_m =
      ReadNumber(const_root, "recovery_threshold_m", filename, c.recovery_threshold_m, 0.0, true);
  c.faults = ParseFaults(const_root["faults"], filename);
  CheckFaults(c, const_root["faults"], filename);
  return c;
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
