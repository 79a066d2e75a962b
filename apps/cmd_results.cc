// `swarmfuse results`: every method on every real dataset, scored by the same
// evaluation, written as one Markdown table (docs/results.md).
#include <fmt/core.h>
#include <fmt/os.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "apps/commands.h"
#include "apps/progress_bar.h"
#include "apps/run_config.h"
#include "eval/metrics.h"
#include "eval/results_io.h"
#include "io/atomic_file.h"
#include "io/importers/dataset_paths.h"
#include "io/importers/miluv_importer.h"
#include "io/importers/mrclam_importer.h"
#include "io/importers/murp_importer.h"
#include "io/log_writer.h"

namespace swarmfuse::apps {
namespace {

namespace fs = std::filesystem;

struct Dataset {
  std::string name;
  std::function<SwarmLog(uint64_t vio_seed)> load;
  eval::EvalOptions eval;
  // VIO synthesized from motion capture with a drift seed (MiLUV, MURP): run
  // once per seed. MRCLAM's odometry is real: one run.
  bool synthetic_vio = true;
  // The dataset's odometry noise for the graph estimators, where it is not
  // VIO's (MRCLAM's wheel odometry).
  std::function<void(RunConfig&)> sensor_config;
};

struct Method {
  std::string name, preset, title;
  // The true start heights as init.height_offsets (an oracle row).
  bool start_heights = false;
};

// MURP's ground truth comes at 1 Hz (the rows of its 1 s range averages), so
// truth is interpolated between rows, as the importer does to synthesize VIO;
// with the default 0.1 s limit only estimates stamped exactly on a row would
// be scored.
eval::EvalOptions MurpEvalOptions() {
  eval::EvalOptions e;
  e.max_gt_gap_s = 1.5;
  return e;
}

std::vector<Dataset> Datasets(const fs::path& root, double max_s) {
  std::vector<Dataset> out;
  out.push_back({"MiLUV cirObstacles_3_random_0",
                 [=](uint64_t seed) {
                   importers::MiluvOptions o;
                   o.src = root / "miluv";
                   o.max_duration_s = max_s;
                   o.vio.seed = seed;
                   return importers::ImportMiluv(o).log;
                 },
                 eval::EvalOptions{}});
  for (int trial : {13, 14, 15, 16, 17}) {
    out.push_back({fmt::format("MURP trial {}", trial),
                   [=](uint64_t seed) {
                     importers::MurpOptions o;
                     o.src = root / "murp";
                     o.trial = trial;
                     // All 36 antenna-pair ranges: they make the relative yaw
                     // of a stationary agent observable. Lever arms fitted on
                     // another trial, never this one. σ: the error common to
                     // one second's 36 pairs (0.15 m) counted once, as the
                     // factors take them as independent (docs/datasets.md).
                     o.per_antenna = true;
                     o.uwb_std_m = importers::kMurpPerAntennaIndependentStdM;
                     o.calibration_trial = trial == 13 ? 14 : 13;
                     o.max_duration_s = max_s;
                     o.vio.seed = seed;
                     o.vio.rate_hz = importers::kMurpVioRateHz;
                     return importers::ImportMurp(o).log;
                   },
                   MurpEvalOptions()});
  }
  out.push_back({"MRCLAM Dataset6 (+ranges)",
                 [=](uint64_t) {
                   importers::MrclamOptions o;
                   o.src = root / "mrclam";
                   o.range_as_uwb = true;
                   o.max_duration_s = max_s;
                   return importers::ImportMrclam(o).log;
                 },
                 eval::EvalOptions{}, false,
                 [](RunConfig& c) {
                   c.estimator.factors.vio_noise.c_psi = importers::kMrclamOdometryYawVarPerM;
                 }});
  return out;
}

fs::path DataRoot(const std::string& data) {
  fs::path root;
  if (!data.empty()) {
    root = data;
  } else if (auto env = importers::DataRootFromEnv()) {
    root = *env;
  } else {
    root = "../shared/datasets";
  }
  if (!fs::is_directory(root)) {
    throw std::runtime_error("dataset root " + root.string() +
                             " not found; pass --data or set SWARMFUSE_DATA");
  }
  return root;
}

// Every method, or those named by --methods, in table order.
std::vector<Method> ChosenMethods(const std::vector<std::string>& names) {
  std::vector<Method> methods = {
      {"proposed", "proposed", "swarmfuse (proposed)"},
      {"proposed_heights", "proposed", "swarmfuse (proposed) + true start heights", true},
      {"paper", "paper", "original configuration"},
      {"ekf", "ekf", "range EKF (Li et al. 2021)"},
      {"vio_only", "vio_only", "VIO only (true start alignment)"}};
  if (!names.empty()) {
    std::vector<Method> chosen;
    for (const std::string& name : names) {
      auto it = std::find_if(methods.begin(), methods.end(),
                             [&](const Method& m) { return m.name == name; });
      if (it == methods.end()) {
        throw std::runtime_error("--methods: unknown method '" + name +
                                 "' (expected proposed, proposed_heights, paper, ekf or vio_only)");
      }
      chosen.push_back(*it);
    }
    methods = chosen;
  }
  return methods;
}

std::string TableHeader(const fs::path& root, int seeds, double max_s) {
  std::string md;
  md += "# Results on real datasets\n\n";
  md += fmt::format(
      "Regenerate with `swarmfuse results --data {} --out docs/results.md` "
      "({}{}). RMSE and MAE of the real-time (100 Hz) relative estimates ^{{b_k}}P_i "
      "over all ordered pairs, in the observer's yaw-aligned frame, from each pair's "
      "initialization on. Solve times are per Ceres solve on this machine (2 cores, two "
      "estimators replayed in parallel).\n\n",
      root.string(),
      seeds > 1 ? fmt::format("MiLUV and MURP: mean ± sd over the synthesized VIO's drift seeds "
                              "1–{}; MRCLAM's odometry is real, one run",
                              seeds)
                : std::string("VIO drift seed 1"),
      max_s > 0 ? fmt::format(", first {:.0f} s of each log", max_s) : std::string());
  md +=
      "| dataset | method | oracle | x [m] | y [m] | z [m] | yaw [°] | pos [m] | pos MAE [m] | "
      "yaw MAE [°] | xy [m] | z ambiguous | solve ms (median / p95) | init [s] |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  return md;
}

// "m" or "m ± sd" of one figure over the runs that scored any sample; "n/a"
// when none did (never a zero RMSE).
std::string Cell(const std::vector<eval::EvalReport>& reps,
                 double (*field)(const eval::ErrorStats&), int digits) {
  std::vector<double> v;
  for (const auto& r : reps) {
    if (r.realtime.n > 0) v.push_back(field(r.realtime));
  }
  if (v.empty()) return "n/a";
  double mean = 0, var = 0;
  for (double x : v) mean += x / v.size();
  for (double x : v) var += (x - mean) * (x - mean) / std::max<size_t>(1, v.size() - 1);
  std::string out = fmt::format("{:.{}f}", mean, digits);
  if (reps.size() > 1) out += fmt::format(" ± {:.{}f}", std::sqrt(var), digits);
  if (v.size() < reps.size()) out += fmt::format(" ({} of {} runs)", v.size(), reps.size());
  return out;
}

// A Cell of percentages: "%" after the figure, none after "n/a".
std::string Percent(std::string cell) {
  if (cell.rfind("n/a", 0) == 0) return cell;
  const size_t end = cell.find(" (");
  return end == std::string::npos ? cell + "%" : cell.insert(end, "%");
}

// The init column: the mean latest first initialization, or the pairs never
// initialized in each run.
std::string InitCell(const std::vector<eval::EvalReport>& reps) {
  std::vector<std::string> never;
  double mean = 0;
  bool any_never = false;
  for (const auto& r : reps) {
    never.push_back(std::to_string(r.uninitialized_pairs));
    any_never |= r.uninitialized_pairs > 0;
    mean += r.init_time_s / reps.size();
  }
  if (!any_never) return fmt::format("{:.1f}", mean);
  return fmt::format("{} of {} pairs never", fmt::join(never, "/"), reps.front().pairs.size());
}

void PrintRuns(const Method& m, const std::vector<eval::EvalReport>& reps, bool verbose) {
  for (const auto& rep : reps) {
    const auto& s = rep.realtime;
    fmt::print("  {:<34} pos {} m, yaw {}°  ({} samples)\n", m.title,
               s.n ? fmt::format("{:.3f}", s.rmse_pos_m) : "n/a",
               s.n ? fmt::format("{:.2f}", s.rmse_yaw_deg) : "n/a", s.n);
    if (!verbose) continue;
    for (const auto& p : rep.pairs) {
      fmt::print("    {}→{}: init {}, pos {} m, yaw {}° ({} samples)\n", p.observer, p.target,
                 p.init_time_s < 0 ? std::string("never") : fmt::format("{:.1f} s", p.init_time_s),
                 p.realtime.n ? fmt::format("{:.3f}", p.realtime.rmse_pos_m) : "n/a",
                 p.realtime.n ? fmt::format("{:.2f}", p.realtime.rmse_yaw_deg) : "n/a",
                 p.realtime.n);
    }
  }
}

// One row of the table for method m on dataset ds (one report per seed).
std::string TableRow(const Dataset& ds, const Method& m, const RunConfig& config,
                     const std::vector<eval::EvalReport>& reps) {
  using S = eval::ErrorStats;
  const bool has_solves = m.preset == "proposed" || m.preset == "paper";
  std::vector<double> med, p95;
  for (const auto& r : reps) {
    med.push_back(r.solve_ms_median);
    p95.push_back(r.solve_ms_p95);
  }
  std::sort(med.begin(), med.end());
  std::sort(p95.begin(), p95.end());
  return fmt::format(
      "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", ds.name, m.title,
      OracleLabel(config.oracle),
      Cell(
          reps, [](const S& s) { return s.rmse_x_m; }, 3),
      Cell(
          reps, [](const S& s) { return s.rmse_y_m; }, 3),
      Cell(
          reps, [](const S& s) { return s.rmse_z_m; }, 3),
      Cell(
          reps, [](const S& s) { return s.rmse_yaw_deg; }, 2),
      Cell(
          reps, [](const S& s) { return s.rmse_pos_m; }, 3),
      Cell(
          reps, [](const S& s) { return s.mae_pos_m; }, 3),
      Cell(
          reps, [](const S& s) { return s.mae_yaw_deg; }, 2),
      Cell(
          reps, [](const S& s) { return s.rmse_xy_m; }, 3),
      has_solves ? Percent(Cell(
                       reps, [](const S& s) { return 100.0 * s.z_ambiguous_share; }, 0))
                 : std::string("–"),
      has_solves ? fmt::format("{:.1f} / {:.1f}", med[med.size() / 2], p95[p95.size() / 2])
                 : std::string("–"),
      InitCell(reps));
}

// The hand-kept part of the file being replaced, from this line on (the
// simulated results, which this command does not run), survives regeneration.
constexpr char kKeptMarker[] = "<!-- kept by swarmfuse results: below -->";

std::string KeptSection(const fs::path& out) {
  std::ifstream in(out);
  if (!in) return "";
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string old = ss.str();
  const size_t at = old.find(kKeptMarker);
  return at == std::string::npos ? "" : "\n" + old.substr(at);
}

std::string Notes() {
  std::string md;
  md +=
      "\nNotes\n\n"
      "- \"oracle\": the ground truth a row's estimators were given (the run config's "
      "`oracle` inputs, docs/estimator-config.md); no real system has it. The proposed "
      "and original rows have none.\n"
      "- MiLUV and MURP have no VIO: it is synthesized from motion capture with the "
      "simulator's drift model (about 1% of distance, each drone in its own random frame; "
      "docs/datasets.md), once per drift seed. MRCLAM uses the robots' real wheel "
      "odometry.\n"
      "- VIO only is given the true start alignment, which no real system has. On short "
      "logs with little drift it can win; it is a reference, not a competitor.\n"
      "- The z mirror. Ranges between drones that move in horizontal planes cannot tell "
      "whether the other is above or below. MiLUV's downward range sensor (height.csv, "
      "the log's height stream) resolves it: each drone's floor in its VIO frame fixes the "
      "alignment's z, and height factors hold it (docs/estimator-config.md, "
      "estimator.use_height). MURP has no such sensor and its antennas lie in one "
      "horizontal ring, so nothing in the data resolves it: without an oracle each pair "
      "lands on one side by chance, which is the z of the proposed MURP rows. The row "
      "\"+ true start heights\" gets each drone's true start height as init.height_offsets "
      "(an oracle, as the EKF has) and shows the error once the side is right.\n"
      "- \"xy\": the RMSE of the horizontal position alone, which the z mirror does not "
      "touch. \"z ambiguous\": the share of scored estimates the estimator flagged as "
      "ambiguous in z (the estimates' z_ambiguous column): its mirror test "
      "(init.mirror_check_interval_s) had not yet found the window's ranges, detections "
      "and heights to fit the mirror image worse than the alignment. MURP's proposed rows "
      "are flagged throughout: their z is a side taken by chance, and xy is what they "
      "measure. Drones at about one height (MiLUV) stay flagged too, where the two sides "
      "lie close (docs/simulator.md, the height-change scenario).\n"
      "- MiLUV: the drones' 123 ranges to each other and their 194 ranges to the six "
      "fixed anchors, which the log holds as one anchor node whose antennas are the "
      "anchors at their surveyed positions (docs/datasets.md). The estimators place it "
      "like a drone that never moves; it is not scored. The anchors' survey is "
      "calibration of the site, not ground truth of the drones.\n"
      "- MURP: all 36 antenna-pair ranges per agent pair and second, with the lever arms "
      "and each agent pair's range bias calibrated on another trial (14 for 13, else 13), "
      "σ 0.9 m (their common error, σ 0.15 m, counted once when the factors take them as "
      "independent). They make the relative yaw of the stationary agent of trials 13–15 "
      "observable. Ranges and poses come at 1 Hz (1 s averages); VIO is synthesized at "
      "100 Hz from the interpolated poses, and truth is interpolated the same way for "
      "scoring.\n"
      "- The original configuration uses only the measurements of each keyframe's own "
      "frame (within 65 ms). With MiLUV's ~0.5 Hz ranges per drone pair, keyframes almost "
      "never hold one, and it never gathers enough to initialize (with the intermediate "
      "measurements of the proposed configuration it does). This is the method's design "
      "meeting sparse ranges, not a failure of its optimization.\n"
      "- Nothing here was tuned on these recordings: σ values are measured on the data or "
      "calibrated on another trial, everything else is the presets' defaults. MRCLAM's "
      "wheel odometry gets its own yaw noise (estimator.vio_noise.c_psi 1e-2 rad²/m, "
      "measured on Dataset6 against the truth, so Dataset6 is not held out for it; the "
      "VIO default is 3e-6). The presets' range loss acts on the long side only "
      "(estimator.uwb_loss_long_only), a choice made after MiLUV showed every large range "
      "error long; with one MiLUV sequence it is not held out, and its scale is the "
      "unchanged default.\n"
      "- \"n/a\": no estimate was scored (no pair initialized). \"init\": the latest first "
      "initialization over all pairs (mean over seeds), or the pairs never initialized in "
      "each seed's run; for VIO only it counts pairs without an initialization event: it "
      "needs none and is scored from the start.\n";
  return md;
}

}  // namespace

struct ResultsArgs {
  std::string data, out = "docs/results.md", only, dump;
  double max_s = 0.0;
  uint64_t first_seed = 1;
  int seeds = 5;
  std::vector<std::string> methods;
  bool verbose = false;
};

fs::path DumpDir(const ResultsArgs& a, const Dataset& ds, uint64_t seed, int runs) {
  std::string name = ds.name;
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  fs::path dir = fs::path(a.dump) / name;
  return runs > 1 ? dir / fmt::format("seed{}", seed) : dir;
}

// Every method on one dataset, once per VIO seed: the dataset's table rows.
std::string RunDataset(const ResultsArgs& a, const Dataset& ds,
                       const std::vector<Method>& methods) {
  const int runs = ds.synthetic_vio ? std::max(1, a.seeds) : 1;
  std::vector<std::vector<eval::EvalReport>> reps(methods.size());
  std::vector<RunConfig> configs(methods.size());
  for (int k = 0; k < runs; ++k) {
    const uint64_t seed = a.first_seed + k;
    fmt::print("{}: importing{}\n", ds.name,
               runs > 1 ? fmt::format(" (VIO seed {}, {} of {})", seed, k + 1, runs) : "");
    const SwarmLog log = ds.load(seed);
    if (!a.dump.empty()) io::WriteLog(log, DumpDir(a, ds, seed, runs) / "log");
    for (size_t i = 0; i < methods.size(); ++i) {
      const Method& m = methods[i];
      configs[i] = PresetConfig(m.preset);
      // The same start heights the EKF gets, to pick the side of the z
      // mirror that horizontal motion leaves (docs/results.md notes).
      if (m.start_heights) configs[i].oracle.start_heights = true;
      if (ds.sensor_config && (m.preset == "proposed" || m.preset == "paper")) {
        ds.sensor_config(configs[i]);
      }
      ProgressBar bar(fmt::format("{} / {}", ds.name, m.name));
      const eval::ReplayResult r = RunMethod(log, configs[i], [&](double f) { bar.Update(f); });
      bar.Finish();
      reps[i].push_back(eval::Evaluate(log, r, ds.eval));
      PrintRuns(m, {reps[i].back()}, a.verbose);
      if (!a.dump.empty()) {
        eval::WriteResults(r, configs[i].method, DumpDir(a, ds, seed, runs) / m.name);
      }
    }
  }
  std::string md;
  for (size_t i = 0; i < methods.size(); ++i) md += TableRow(ds, methods[i], configs[i], reps[i]);
  return md;
}

void AddResultsCommand(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "results", "Run every method on every real dataset and write docs/results.md");
  auto a = std::make_shared<ResultsArgs>();
  cmd->add_option("--data", a->data,
                  "Dataset root holding miluv/, murp/, mrclam/ (default: $SWARMFUSE_DATA, then "
                  "../shared/datasets)");
  cmd->add_option("--out", a->out, "Markdown file to write")->capture_default_str();
  cmd->add_option("--max-duration", a->max_s, "Use only the first S seconds of each log (0: all)")
      ->capture_default_str();
  cmd->add_option("--seed", a->first_seed, "First seed of the synthesized VIO drift")
      ->capture_default_str();
  cmd->add_option("--seeds", a->seeds,
                  "Run the datasets with synthesized VIO (MiLUV, MURP) with this many drift "
                  "seeds, from --seed on; cells are mean ± sd")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--only", a->only,
                  "Run only the datasets whose name contains this text (for diagnosis; the "
                  "table then lists only those)");
  cmd->add_option("--dump", a->dump,
                  "Also write each run's estimates under DIR/<dataset>[/seedN]/<method>/ (as "
                  "`swarmfuse run` does) and each log under DIR/<dataset>[/seedN]/log/");
  cmd->add_flag("--verbose", a->verbose, "Print every pair's RMSE and initialization time");
  cmd->add_option("--methods", a->methods,
                  "Run only these methods (proposed, proposed_heights, paper, ekf, vio_only; "
                  "default: all)");
  cmd->callback([a, &exit_code]() {
    const fs::path root = DataRoot(a->data);
    const std::vector<Method> methods = ChosenMethods(a->methods);
    std::string md = TableHeader(root, a->seeds, a->max_s);
    const auto t0 = std::chrono::steady_clock::now();
    for (const auto& ds : Datasets(root, a->max_s)) {
      if (!a->only.empty() && ds.name.find(a->only) == std::string::npos) continue;
      md += RunDataset(*a, ds, methods);
    }
    md += Notes();
    md += KeptSection(a->out);
    const fs::path out = a->out;
    fs::create_directories(out.parent_path().empty() ? fs::path(".") : out.parent_path());
    io::WriteFileAtomic(out, md);
    fmt::print("wrote {} ({:.0f} s)\n", out.string(),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    exit_code = 0;
  });
}

}  // namespace swarmfuse::apps
