// summary.md of `swarmfuse experiment`: configurations averaged over seeds,
// the pruning effect, strategies against drop, and the fault table.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

#include "apps/experiment.h"
#include "eval/statistics.h"

namespace swarmfuse::apps {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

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

// Each strategy against drop, same scenario, window and pruning.
std::string StrategiesAgainstDrop(const std::vector<ConfigMeans>& means) {
  std::string s;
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

}  // namespace

std::string FormatSummaryMarkdown(const std::vector<RunRow>& all_rows, int parallel_jobs) {
  // The sections below compare configurations on clean runs; fault runs go
  // to the fault table at the end.
  std::vector<RunRow> rows;
  for (const RunRow& r : all_rows) {
    if (r.fault == "clean") rows.push_back(r);
  }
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

  s += StrategiesAgainstDrop(means);
  const std::string faults = FormatFaultTable(all_rows);
  if (!faults.empty()) s += "\n" + faults;
  return s;
}

namespace {

// Per fault and configuration: what the fault did, seed by seed against the
// clean run of the same seed.
struct FaultSummary {
  std::string scenario, fault;
  int seeds = 0, failures = 0, never_recovered = 0;
  std::vector<double> rmse, ratio, ratio_unaffected, ratio_yaw, scored, recovery;
};

std::string Median(std::vector<double> v, int decimals) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return "—";
  return Num(eval::Median(std::move(v)), decimals);
}

// "1.23× (max 1.50×)" over the seeds.
std::string Ratios(const std::vector<double>& v) {
  std::vector<double> f;
  for (double x : v) {
    if (std::isfinite(x)) f.push_back(x);
  }
  if (f.empty()) return "—";
  return fmt::format("{:.2f}× (max {:.2f}×)", Mean(f), *std::max_element(f.begin(), f.end()));
}

double Div(double a, double b) {
  return std::isfinite(a) && std::isfinite(b) && b > 0 ? a / b : kNaN;
}

}  // namespace

std::string FormatFaultTable(const std::vector<RunRow>& rows) {
  using Key = std::tuple<std::string, int, std::string, bool>;
  const auto key = [](const RunRow& r) { return Key{r.scenario, r.window, r.strategy, r.pruning}; };
  std::map<std::pair<Key, uint64_t>, const RunRow*> clean;
  bool any_fault = false;
  for (const RunRow& r : rows) {
    if (r.fault == "clean") clean[{key(r), r.seed}] = &r;
    any_fault = any_fault || r.fault != "clean";
  }
  if (!any_fault) return "";
  std::vector<FaultSummary> out;
  std::map<std::pair<Key, std::string>, size_t> index;
  for (const RunRow& r : rows) {
    auto [it, inserted] = index.try_emplace({key(r), r.fault}, out.size());
    if (inserted) {
      out.emplace_back();
      out.back().scenario = r.scenario;
      out.back().fault = r.fault;
    }
    FaultSummary& f = out[it->second];
    ++f.seeds;
    f.failures += r.Failed();
    f.rmse.push_back(r.realtime.rmse_pos_m);
    f.scored.push_back(100 * r.scored_fraction);
    if (r.recovery_s < 0) ++f.never_recovered;
    if (r.recovery_s >= 0) f.recovery.push_back(r.recovery_s);
    const auto c = clean.find({key(r), r.seed});
    if (c == clean.end()) continue;
    f.ratio.push_back(Div(r.realtime.rmse_pos_m, c->second->realtime.rmse_pos_m));
    f.ratio_yaw.push_back(Div(r.realtime.rmse_yaw_deg, c->second->realtime.rmse_yaw_deg));
    if (r.fault_drone >= 0) {
      f.ratio_unaffected.push_back(
          Div(r.rmse_pos_m_unaffected, PooledRmseWithout(c->second->pairs, r.fault_drone)));
    }
  }
  std::string s = "## Faults\n\n";
  s += "Each fault against the clean run of the same seed and configuration (docs/robustness.md): "
       "RMSE of the real-time stream over all pairs, its ratio to the clean run (mean over seeds, "
       "and the worst seed), the same over the pairs without the fault's drone, the share of time "
       "scored, the time until every pair with the fault's drone is tracked again (median over "
       "seeds; *never*: seeds where some pair was not), and failures (runs that threw, emitted a "
       "non-finite estimate or scored nothing).\n\n";
  s += "| scenario | fault | seeds | RMSE pos [m] | × clean | × clean, pairs without the drone | "
       "yaw × clean | scored | recovery [s] | never | failures |\n";
  s += "|---|---|---:|---:|---|---|---|---:|---:|---:|---:|\n";
  for (const FaultSummary& f : out) {
    s += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {}% | {} | {} | {} |\n", f.scenario,
                     f.fault, f.seeds, Num(Mean(f.rmse), 3), Ratios(f.ratio),
                     Ratios(f.ratio_unaffected), Ratios(f.ratio_yaw), Num(Mean(f.scored), 1),
                     Median(f.recovery, 1), f.never_recovered, f.failures);
  }
  return s;
}

}  // namespace swarmfuse::apps
