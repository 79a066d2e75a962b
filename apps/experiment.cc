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
#include <thread>
#include <tuple>

#include "apps/provenance.h"
#include "sim/scenario.h"
#include "sim/simulator.h"

namespace swarmfuse::apps {
namespace fs = std::filesystem;
using marginalization::MarginalizationStrategy;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Top-level fields handed to ParseRunConfig, so that the estimator block has
// exactly the schema (and the error messages) of a run config.
const std::set<std::string>& RunConfigKeys() {
  static const std::set<std::string> keys = {"preset", "estimator", "comm", "threads",
                                             "prediction_hz"};
  return keys;
}
const std::set<std::string>& ExperimentKeys() {
  static const std::set<std::string> keys = {"scenarios",  "seeds",    "windows",      "pruning",
                                             "strategies", "settle_s", "timeseries_hz"};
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

double Median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Empty ErrorStats (nothing scored) read as NaN rather than a perfect 0.
eval::ErrorStats OrNaN(eval::ErrorStats s) {
  if (s.n > 0) return s;
  s.rmse_x_m = s.rmse_y_m = s.rmse_z_m = s.rmse_yaw_deg = s.rmse_pos_m = kNaN;
  return s;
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
        const std::string s = n.Scalar();
        const auto& builtins = sim::BuiltinScenarioNames();
        ExperimentScenario sc;
        sc.source = s;
        if (std::find(builtins.begin(), builtins.end(), s) == builtins.end()) {
          fs::path p(s);
          if (p.is_relative()) p = base_dir / p;
          if (!fs::exists(p)) {
            std::string list;
            for (const auto& b : builtins) list += (list.empty() ? "" : ", ") + b;
            Fail(filename, n,
                 fmt::format("field '{}': '{}' is neither a built-in scenario ({}) nor a file "
                             "(relative paths are from {})",
                             path, s, list, base_dir.string()));
          }
          sc.source = p.lexically_normal().string();
        }
        try {
          sc.name = sim::LoadScenario(sc.source).name;
        } catch (const std::exception& e) {
          Fail(filename, n, fmt::format("field '{}': {}", path, e.what()));
        }
        if (!names.insert(sc.name).second) {
          Fail(filename, n, fmt::format("field '{}': a second scenario named '{}'", path, sc.name));
        }
        return sc;
      });
  // Equal sources are caught by the name check above.
  c.seeds = ReadAxis<uint64_t>(
      const_root, "seeds", filename, c.seeds, [&](const YAML::Node& n, const std::string& path) {
        const std::string& s = n.Scalar();
        if (s.empty() || s.size() > 19 || s.find_first_not_of("0123456789") != std::string::npos) {
          Fail(filename, n,
               fmt::format("field '{}': cannot read '{}' as a non-negative integer", path, s));
        }
        return static_cast<uint64_t>(std::stoull(s));
      });
  c.windows = ReadAxis<int>(
      const_root, "windows", filename, c.windows,
      [&](const YAML::Node& n, const std::string& path) {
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
  c.pruning = ReadAxis<bool>(
      const_root, "pruning", filename, c.pruning,
      [&](const YAML::Node& n, const std::string& path) {
        try {
          return n.as<bool>();
        } catch (const YAML::Exception&) {
          Fail(filename, n,
               fmt::format("field '{}': cannot read '{}' as a boolean", path, n.Scalar()));
        }
      });
  c.strategies = ReadAxis<MarginalizationStrategy>(
      const_root, "strategies", filename, c.strategies,
      [&](const YAML::Node& n, const std::string& path) {
        try {
          return marginalization::ParseMarginalizationStrategy(n.Scalar());
        } catch (const std::exception& e) {
          Fail(filename, n, fmt::format("field '{}': {}", path, e.what()));
        }
      });
  c.eval.settle_s = ReadNumber(const_root, "settle_s", filename, c.eval.settle_s, 0.0, false);
  c.timeseries_hz = ReadNumber(const_root, "timeseries_hz", filename, c.timeseries_hz, 0.0, true);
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
          for (bool p : config.pruning) cells.push_back({s, seed, w, p, st});
        }
      }
    }
  }
  return cells;
}

std::string RunId(const ExperimentConfig& config, const ExperimentCell& cell) {
  return SanitizeId(fmt::format("{}_s{}_w{}_{}_{}", config.scenarios.at(cell.scenario).name,
                                cell.seed, cell.window, marginalization::ToString(cell.strategy),
                                cell.pruning ? "pruned" : "unpruned"));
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
  return c;
}

RunRow SummarizeRun(const ExperimentConfig& config, const ExperimentCell& cell,
                    const eval::EvalReport& report, const eval::ReplayResult& result,
                    const RunConfig& run_config) {
  RunRow r;
  r.run_id = RunId(config, cell);
  r.scenario = config.scenarios.at(cell.scenario).name;
  r.seed = cell.seed;
  r.strategy = marginalization::ToString(cell.strategy);
  r.pruning = cell.pruning;
  r.window = cell.window;
  r.realtime = OrNaN(report.realtime);
  r.solve = OrNaN(report.solve);
  r.solves = report.solves;
  r.solve_ms_median = report.solves ? report.solve_ms_median : kNaN;
  r.solve_ms_p95 = report.solves ? report.solve_ms_p95 : kNaN;
  std::vector<double> res, res0, var, var0, kf;
  for (const SolveStats& s : result.solves) {
    res.push_back(s.residuals);
    res0.push_back(s.residuals_before_pruning);
    var.push_back(s.variables);
    var0.push_back(s.variables_before_pruning);
    kf.push_back(s.keyframes);
  }
  r.residuals = Median(res);
  r.residuals_before_pruning = Median(res0);
  r.variables = Median(var);
  r.variables_before_pruning = Median(var0);
  r.keyframes = Median(kf);
  r.init_time_s = report.init_time_s;
  r.uninitialized_pairs = report.uninitialized_pairs;
  r.wall_s = result.wall_s;
  r.replay_threads = run_config.threads;
  r.solver_threads = run_config.estimator.solver.num_threads;
  return r;
}

std::vector<ErrorSample> RealtimeErrorSeries(const SwarmLog& log, const eval::ReplayResult& result,
                                             double rate_hz, double max_gt_gap_s) {
  const eval::GroundTruth gt(log, max_gt_gap_s);
  // The same time origin as Evaluate's init_time_s.
  Time t0 = std::numeric_limits<double>::infinity();
  for (const auto& v : log.vio) t0 = std::min(t0, v.t);
  if (!std::isfinite(t0)) t0 = 0.0;
  std::vector<const RelativeEstimate*> pred;
  for (const auto& e : result.estimates) {
    if (e.kind == RelativeEstimate::Kind::kPrediction) pred.push_back(&e);
  }
  std::stable_sort(pred.begin(), pred.end(), [](const auto* a, const auto* b) {
    return std::tie(a->observer, a->target, a->t) < std::tie(b->observer, b->target, b->t);
  });
  // The first estimate of each pair in each 1/rate_hz bin of the log clock.
  std::map<std::pair<DroneId, DroneId>, int64_t> last_bin;
  std::vector<ErrorSample> out;
  for (const RelativeEstimate* e : pred) {
    const int64_t bin = static_cast<int64_t>(std::floor((e->t - t0) * rate_hz + 1e-6));
    const auto key = std::make_pair(e->observer, e->target);
    auto it = last_bin.find(key);
    if (it != last_bin.end() && it->second >= bin) continue;
    const auto truth = gt.Relative(e->observer, e->target, e->t);
    if (!truth) continue;
    last_bin[key] = bin;
    const Vector4 d = e->pose.Boxminus(*truth);
    out.push_back(
        {e->t - t0, e->observer, e->target, d.head<3>().norm(), std::abs(d[3]) * 180.0 / M_PI});
  }
  std::stable_sort(out.begin(), out.end(), [](const ErrorSample& a, const ErrorSample& b) {
    return std::tie(a.t, a.observer, a.target) < std::tie(b.t, b.observer, b.target);
  });
  return out;
}

void WriteRunsCsv(const std::vector<RunRow>& rows, const fs::path& path) {
  // Written to a temporary and renamed, so that a reader never sees half a
  // file while the experiment rewrites it.
  const fs::path tmp = path.string() + ".tmp";
  {
    auto out = fmt::output_file(tmp.string());
    out.print(
        "run_id,scenario,seed,strategy,pruning,window,rmse_x_m,rmse_y_m,rmse_z_m,rmse_yaw_deg,"
        "rmse_pos_m,solve_rmse_pos_m,solve_rmse_yaw_deg,scored_estimates,solve_ms_median,"
        "solve_ms_p95,solves,residuals_median,residuals_before_pruning_median,variables_median,"
        "variables_before_pruning_median,keyframes_median,init_time_s,uninitialized_pairs,wall_s,"
        "replay_threads,solver_threads,provenance\n");
    for (const RunRow& r : rows) {
      out.print(
          "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
          r.run_id, r.scenario, r.seed, r.strategy, r.pruning ? "true" : "false", r.window,
          r.realtime.rmse_x_m, r.realtime.rmse_y_m, r.realtime.rmse_z_m, r.realtime.rmse_yaw_deg,
          r.realtime.rmse_pos_m, r.solve.rmse_pos_m, r.solve.rmse_yaw_deg, r.realtime.n,
          r.solve_ms_median, r.solve_ms_p95, r.solves, r.residuals, r.residuals_before_pruning,
          r.variables, r.variables_before_pruning, r.keyframes, r.init_time_s,
          r.uninitialized_pairs, r.wall_s, r.replay_threads, r.solver_threads, kProvenanceFile);
    }
  }
  fs::rename(tmp, path);
}

void WriteTimeseriesCsv(const std::vector<ErrorSample>& samples, const fs::path& path) {
  auto out = fmt::output_file(path.string());
  out.print("t,observer,target,err_pos_m,err_yaw_deg\n");
  for (const ErrorSample& s : samples) {
    out.print("{:.3f},{},{},{:.6g},{:.6g}\n", s.t, s.observer, s.target, s.err_pos_m,
              s.err_yaw_deg);
  }
}

namespace {

// Mean over the finite values (NaN marks "nothing measured").
double Mean(const std::vector<double>& v) {
  double sum = 0;
  int n = 0;
  for (double x : v) {
    if (std::isfinite(x)) {
      sum += x;
      ++n;
    }
  }
  return n ? sum / n : kNaN;
}

struct ConfigMeans {
  std::string scenario, strategy;
  int window = 0;
  bool pruning = false;
  int seeds = 0;
  double rmse_pos = 0, rmse_yaw = 0, solve_rmse_pos = 0, ms_median = 0, ms_p95 = 0;
  double residuals = 0, residuals0 = 0, variables = 0, variables0 = 0, keyframes = 0;
  double init_s = 0;
  int uninitialized = 0;
};

std::vector<ConfigMeans> AverageOverSeeds(const std::vector<RunRow>& rows) {
  using Key = std::tuple<std::string, int, std::string, bool>;
  std::vector<Key> order;
  std::map<Key, std::vector<const RunRow*>> groups;
  for (const RunRow& r : rows) {
    const Key k{r.scenario, r.window, r.strategy, r.pruning};
    if (!groups.count(k)) order.push_back(k);
    groups[k].push_back(&r);
  }
  std::vector<ConfigMeans> out;
  for (const Key& k : order) {
    const auto& g = groups[k];
    auto mean = [&](auto field) {
      std::vector<double> v;
      for (const RunRow* r : g) v.push_back(field(*r));
      return Mean(v);
    };
    ConfigMeans m;
    std::tie(m.scenario, m.window, m.strategy, m.pruning) = k;
    m.seeds = static_cast<int>(g.size());
    m.rmse_pos = mean([](const RunRow& r) { return r.realtime.rmse_pos_m; });
    m.rmse_yaw = mean([](const RunRow& r) { return r.realtime.rmse_yaw_deg; });
    m.solve_rmse_pos = mean([](const RunRow& r) { return r.solve.rmse_pos_m; });
    m.ms_median = mean([](const RunRow& r) { return r.solve_ms_median; });
    m.ms_p95 = mean([](const RunRow& r) { return r.solve_ms_p95; });
    m.residuals = mean([](const RunRow& r) { return r.residuals; });
    m.residuals0 = mean([](const RunRow& r) { return r.residuals_before_pruning; });
    m.variables = mean([](const RunRow& r) { return r.variables; });
    m.variables0 = mean([](const RunRow& r) { return r.variables_before_pruning; });
    m.keyframes = mean([](const RunRow& r) { return r.keyframes; });
    m.init_s = mean([](const RunRow& r) { return r.init_time_s >= 0 ? r.init_time_s : kNaN; });
    for (const RunRow* r : g) m.uninitialized += r->uninitialized_pairs;
    out.push_back(m);
  }
  return out;
}

std::string Num(double v, int decimals) {
  return std::isfinite(v) ? fmt::format("{:.{}f}", v, decimals) : "—";
}
// Relative change in percent, signed.
std::string Pct(double now, double before) {
  if (!std::isfinite(now) || !std::isfinite(before) || before == 0) return "—";
  return fmt::format("{:+.1f}%", 100.0 * (now / before - 1.0));
}
std::string Reduction(double now, double before) {
  if (!std::isfinite(now) || !std::isfinite(before) || before == 0) return "—";
  return fmt::format("{:.1f}%", 100.0 * (1.0 - now / before));
}
std::string Ratio(double num, double den) {
  if (!std::isfinite(num) || !std::isfinite(den) || den <= 0) return "—";
  return fmt::format("{:.2f}×", num / den);
}

}  // namespace

std::string FormatSummaryMarkdown(const std::vector<RunRow>& rows, int parallel_jobs) {
  const std::vector<ConfigMeans> means = AverageOverSeeds(rows);
  std::string s;
  s += "## Runs, averaged over seeds\n\n";
  s += "RMSE of the real-time stream unless marked *solve*; solve times in ms; residuals, "
       "variables and keyframes are medians over solves.\n\n";
  s +=
      "| scenario | window | strategy | pruning | seeds | RMSE pos [m] | RMSE yaw [°] | solve RMSE "
      "pos [m] | solve ms median | solve ms p95 | residuals | variables | keyframes | init [s] | "
      "uninit. pairs |\n";
  s += "|---|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const ConfigMeans& m : means) {
    s += fmt::format(
        "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
        m.scenario, m.window, m.strategy, m.pruning ? "on" : "off", m.seeds, Num(m.rmse_pos, 3),
        Num(m.rmse_yaw, 2), Num(m.solve_rmse_pos, 3), Num(m.ms_median, 2), Num(m.ms_p95, 2),
        Num(m.residuals, 0), Num(m.variables, 0), Num(m.keyframes, 0), Num(m.init_s, 1),
        m.uninitialized);
  }

  // Pruning on against off, same scenario, window and strategy.
  auto find = [&](const ConfigMeans& m, bool pruning) -> const ConfigMeans* {
    for (const ConfigMeans& o : means) {
      if (o.scenario == m.scenario && o.window == m.window && o.strategy == m.strategy &&
          o.pruning == pruning) {
        return &o;
      }
    }
    return nullptr;
  };
  std::string effect;
  for (const ConfigMeans& on : means) {
    if (!on.pruning) continue;
    const ConfigMeans* off = find(on, false);
    if (!off) continue;
    effect += fmt::format(
        "| {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", on.scenario, on.window, on.strategy,
        Reduction(on.residuals, off->residuals), Reduction(on.variables, off->variables),
        Ratio(off->ms_median, on.ms_median), Pct(on.rmse_pos, off->rmse_pos),
        Reduction(on.residuals, on.residuals0), Reduction(on.variables, on.variables0));
  }
  if (!effect.empty()) {
    s += "\n## Effect of hover pruning\n\n";
    s += "Pruned run against the unpruned run of the same scenario, window and strategy (means "
         "over seeds). *In-run* compares the pruned window with what it would hold unpruned.\n\n";
    if (parallel_jobs > 1) {
      s += fmt::format(
          "**Speed-ups here are rough:** {} runs shared the cores, and a run's solve times "
          "depend on what ran beside it (by a third or more on 2 cores). Rerun the cells with "
          "`--jobs 1` to measure them.\n\n",
          parallel_jobs);
    }
    s += "| scenario | window | strategy | residuals −% | variables −% | solve speedup | RMSE pos "
         "change | residuals −% (in-run) | variables −% (in-run) |\n";
    s += "|---|---:|---|---:|---:|---:|---:|---:|---:|\n";
    s += effect;
  }

  // Each strategy against drop, same scenario, window and pruning.
  std::string vs_drop;
  for (const ConfigMeans& m : means) {
    if (m.strategy == "drop") continue;
    const ConfigMeans* drop = nullptr;
    for (const ConfigMeans& o : means) {
      if (o.scenario == m.scenario && o.window == m.window && o.pruning == m.pruning &&
          o.strategy == "drop") {
        drop = &o;
      }
    }
    if (!drop) continue;
    vs_drop += fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", m.scenario, m.window,
                           m.pruning ? "on" : "off", m.strategy, Pct(m.rmse_pos, drop->rmse_pos),
                           Pct(m.solve_rmse_pos, drop->solve_rmse_pos),
                           Ratio(m.ms_median, drop->ms_median));
  }
  if (!vs_drop.empty()) {
    s += "\n## Strategies against drop\n\n";
    s += "| scenario | window | pruning | strategy | RMSE pos change | solve RMSE pos change | "
         "solve time (× drop) |\n";
    s += "|---|---:|---|---|---:|---:|---:|\n";
    s += vs_drop;
  }
  return s;
}

ExperimentResult RunExperiment(const ExperimentConfig& config, const ExperimentOptions& options,
                               const fs::path& out_dir, const std::string& config_text) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<ExperimentCell> cells = ExpandGrid(config);
  const int jobs = std::max(1, std::min<int>(options.jobs, static_cast<int>(cells.size())));
  const bool single_threaded = options.jobs > 1;
  fs::create_directories(out_dir);
  if (options.write_timeseries) fs::create_directories(out_dir / "timeseries");
  if (!config_text.empty()) {
    std::ofstream(out_dir / "experiment.yaml") << config_text;
  }

  // One simulated log per (scenario, seed), made by the first cell that
  // needs it (others wait on the mutex) and freed after its last cell.
  struct LogSlot {
    std::mutex mu;
    std::shared_ptr<const SwarmLog> log;
    int remaining = 0;
  };
  std::map<std::pair<size_t, uint64_t>, LogSlot> slots;
  for (const ExperimentCell& c : cells) ++slots[{c.scenario, c.seed}].remaining;

  std::vector<RunRow> rows(cells.size());
  std::vector<bool> done(cells.size(), false);
  std::mutex rows_mu;
  std::atomic<size_t> n_done{0};
  std::vector<std::atomic<double>> worker_fraction(jobs);
  for (auto& f : worker_fraction) f = 0.0;
  auto report = [&](size_t finished) {
    if (!options.progress) return;
    double sum = static_cast<double>(finished);
    for (const auto& f : worker_fraction) sum += f.load();
    options.progress(sum / cells.size(), fmt::format("{}/{} runs", finished, cells.size()));
  };

  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  auto run_cell = [&](int worker, size_t i) {
    const ExperimentCell& cell = cells[i];
    LogSlot& slot = slots.at({cell.scenario, cell.seed});
    std::shared_ptr<const SwarmLog> log;
    {
      std::lock_guard<std::mutex> lock(slot.mu);
      if (!slot.log) {
        slot.log = std::make_shared<const SwarmLog>(
            sim::SimulateScenario(config.scenarios[cell.scenario].source, cell.seed));
      }
      log = slot.log;
    }
    const RunConfig rc = CellRunConfig(config, cell, single_threaded);
    const eval::ReplayResult result = RunMethod(*log, rc, [&](double f) {
      worker_fraction[worker] = f;
      report(n_done.load());
    });
    const eval::EvalReport ev = eval::Evaluate(*log, result, config.eval);
    RunRow row = SummarizeRun(config, cell, ev, result, rc);
    if (options.write_timeseries) {
      WriteTimeseriesCsv(
          RealtimeErrorSeries(*log, result, config.timeseries_hz, config.eval.max_gt_gap_s),
          out_dir / "timeseries" / (row.run_id + ".csv"));
    }
    {
      std::lock_guard<std::mutex> lock(slot.mu);
      if (--slot.remaining == 0) slot.log.reset();
    }
    worker_fraction[worker] = 0.0;
    size_t finished;
    {
      // runs.csv is rewritten after every run so that an interrupted
      // experiment keeps what it finished.
      std::lock_guard<std::mutex> lock(rows_mu);
      rows[i] = std::move(row);
      done[i] = true;
      finished = ++n_done;
      std::vector<RunRow> so_far;
      for (size_t k = 0; k < rows.size(); ++k) {
        if (done[k]) so_far.push_back(rows[k]);
      }
      WriteRunsCsv(so_far, out_dir / "runs.csv");
    }
    report(finished);
  };
  auto worker = [&](int w) {
    while (!failed) {
      const size_t i = next++;
      if (i >= cells.size()) return;
      try {
        run_cell(w, i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(rows_mu);
        if (!error) error = std::current_exception();
        failed = true;
      }
    }
  };
  std::vector<std::thread> threads;
  for (int w = 0; w < jobs; ++w) threads.emplace_back(worker, w);
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);

  {
    std::ofstream md(out_dir / "summary.md");
    md << "# Experiment summary\n\n" << FormatSummaryMarkdown(rows, jobs);
  }
  ExperimentResult r;
  r.rows = std::move(rows);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.jobs = jobs;
  return r;
}

}  // namespace swarmfuse::apps
