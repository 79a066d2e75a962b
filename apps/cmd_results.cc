// `swarmfuse results`: every method on every real dataset, scored by the same
// evaluation, written as one Markdown table (docs/results.md).
#include <fmt/core.h>
#include <fmt/os.h>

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
  std::function<SwarmLog()> load;
  eval::EvalOptions eval;
};

struct Method {
  std::string preset, title;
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

std::vector<Dataset> Datasets(const fs::path& root, double max_s, uint64_t seed) {
  std::vector<Dataset> out;
  out.push_back({"MiLUV cirObstacles_3_random_0",
                 [=]() {
                   importers::MiluvOptions o;
                   o.src = root / "miluv";
                   o.max_duration_s = max_s;
                   o.vio.seed = seed;
                   return importers::ImportMiluv(o).log;
                 },
                 eval::EvalOptions{}});
  for (int trial : {13, 14, 15, 16, 17}) {
    out.push_back({fmt::format("MURP trial {}", trial),
                   [=]() {
                     importers::MurpOptions o;
                     o.src = root / "murp";
                     o.trial = trial;
                     // Calibrate the range bias on another trial, never this one.
                     o.calibration_trial = trial == 13 ? 14 : 13;
                     o.max_duration_s = max_s;
                     o.vio.seed = seed;
                     o.vio.rate_hz = importers::kMurpVioRateHz;
                     return importers::ImportMurp(o).log;
                   },
                   MurpEvalOptions()});
  }
  out.push_back({"MRCLAM Dataset6 (+ranges)",
                 [=]() {
                   importers::MrclamOptions o;
                   o.src = root / "mrclam";
                   o.range_as_uwb = true;
                   o.max_duration_s = max_s;
                   return importers::ImportMrclam(o).log;
                 },
                 eval::EvalOptions{}});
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
  std::vector<Method> methods = {{"proposed", "swarmfuse (proposed)"},
                                 {"paper", "original configuration"},
                                 {"ekf", "range EKF (Li et al. 2021)"},
                                 {"vio_only", "VIO only (true start alignment)"}};
  if (!names.empty()) {
    std::vector<Method> chosen;
    for (const std::string& name : names) {
      auto it = std::find_if(methods.begin(), methods.end(),
                             [&](const Method& m) { return m.preset == name; });
      if (it == methods.end()) {
        throw std::runtime_error("--methods: unknown method '" + name +
                                 "' (expected proposed, paper, ekf or vio_only)");
      }
      chosen.push_back(*it);
    }
    methods = chosen;
  }
  return methods;
}

std::string TableHeader(const fs::path& root, uint64_t seed, double max_s) {
  std::string md;
  md += "# Results on real datasets\n\n";
  md += fmt::format(
      "Regenerate with `swarmfuse results --data {} --out docs/results.md` "
      "(VIO drift seed {}{}). RMSE of the real-time (100 Hz) relative estimates ^{{b_k}}P_i "
      "over all ordered pairs, in the observer's yaw-aligned frame, from each pair's "
      "initialization on. Solve times are per Ceres solve on this machine (2 cores, two "
      "estimators replayed in parallel).\n\n",
      root.string(), seed,
      max_s > 0 ? fmt::format(", first {:.0f} s of each log", max_s) : std::string());
  md +=
      "| dataset | method | oracle | x [m] | y [m] | z [m] | yaw [°] | pos [m] | solve ms "
      "(median / p95) | init [s] |\n|---|---|---|---|---|---|---|---|---|---|\n";
  return md;
}

// One row of the table for method m on dataset ds, and its console lines.
std::string TableRow(const Dataset& ds, const Method& m, const RunConfig& config,
                     const eval::EvalReport& rep, bool verbose) {
  std::string md;
  const auto& s = rep.realtime;
  const bool has_solves = m.preset == "proposed" || m.preset == "paper";
  // No scored sample is "n/a", never a zero RMSE.
  auto num = [&](double v, int digits) {
    return s.n == 0 ? std::string("n/a") : fmt::format("{:.{}f}", v, digits);
  };
  md += fmt::format(
      "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", ds.name, m.title,
      OracleLabel(config.oracle), num(s.rmse_x_m, 3), num(s.rmse_y_m, 3), num(s.rmse_z_m, 3),
      num(s.rmse_yaw_deg, 2), num(s.rmse_pos_m, 3),
      has_solves ? fmt::format("{:.1f} / {:.1f}", rep.solve_ms_median, rep.solve_ms_p95)
                 : std::string("–"),
      rep.uninitialized_pairs > 0
          ? fmt::format("{} of {} pairs never", rep.uninitialized_pairs, rep.pairs.size())
          : fmt::format("{:.1f}", rep.init_time_s));
  fmt::print("  {:<34} pos {} m, yaw {}°  ({} samples)\n", m.title, num(s.rmse_pos_m, 3),
             num(s.rmse_yaw_deg, 2), s.n);
  if (verbose) {
    for (const auto& p : rep.pairs) {
      fmt::print("    {}→{}: init {}, pos {} m, yaw {}° ({} samples)\n", p.observer, p.target,
                 p.init_time_s < 0 ? std::string("never") : fmt::format("{:.1f} s", p.init_time_s),
                 p.realtime.n ? fmt::format("{:.3f}", p.realtime.rmse_pos_m) : "n/a",
                 p.realtime.n ? fmt::format("{:.2f}", p.realtime.rmse_yaw_deg) : "n/a",
                 p.realtime.n);
    }
  }
  return md;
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
      "`oracle` inputs, docs/estimator-config.md); no real system has it.\n"
      "- MiLUV and MURP have no VIO: it is synthesized from motion capture with the "
      "simulator's drift model (about 1% of distance, each drone in its own random frame; "
      "docs/datasets.md). MRCLAM uses the robots' real wheel odometry.\n"
      "- VIO only is given the true start alignment, which no real system has. On short "
      "logs with little drift it can win; it is a reference, not a competitor.\n"
      "- The EKF is given each drone's true start height (docs/baselines.md). The proposed "
      "and original configurations get the same heights, as init.height_offsets: their "
      "initialization holds the alignment's z there, which picks the side of the z mirror "
      "that drones moving in horizontal planes leave (MURP: agents at fixed heights 1.25 m "
      "apart); after that only the measurements hold z. Logs with a downward height sensor "
      "(MiLUV's height.csv) get no such oracle: the sensor picks the side and holds z "
      "(`--start-heights` of `swarmfuse results`).\n"
      "- MURP ranges and poses come at 1 Hz (1 s averages). Its VIO is synthesized at 100 Hz "
      "from the interpolated poses, and truth is interpolated the same way for scoring. "
      "In trials 13–15 agent 1 never moves: seen from it, the others can turn freely "
      "about it (no detections in MURP), so its two pairs never initialize; its own yaw "
      "is unobservable from ranges, so the yaw RMSE of pairs involving it is meaningless.\n"
      "- The original configuration uses only the measurements of each keyframe's own "
      "frame (within 65 ms). With MiLUV's ~0.5 Hz and MURP's 1 Hz ranges per drone pair, "
      "keyframes almost never hold one, and it never gathers enough to initialize (with "
      "the intermediate measurements of the proposed configuration it does). This is the "
      "method's design meeting sparse ranges, not a failure of its optimization.\n"
      "- \"n/a\": no estimate was scored (no pair initialized). \"init\" for VIO only "
      "counts pairs without an initialization event: it needs none and is scored from the "
      "start.\n";
  return md;
}

}  // namespace

void AddResultsCommand(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "results", "Run every method on every real dataset and write docs/results.md");
  auto data = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>("docs/results.md");
  auto max_s = std::make_shared<double>(0.0);
  auto seed = std::make_shared<uint64_t>(1);
  auto only = std::make_shared<std::string>();
  auto method_list = std::make_shared<std::vector<std::string>>();
  auto verbose = std::make_shared<bool>(false);
  auto dump = std::make_shared<std::string>();
  auto start_heights = std::make_shared<std::string>("auto");
  cmd->add_option("--data", *data,
                  "Dataset root holding miluv/, murp/, mrclam/ (default: $SWARMFUSE_DATA, then "
                  "../shared/datasets)");
  cmd->add_option("--out", *out, "Markdown file to write")->capture_default_str();
  cmd->add_option("--max-duration", *max_s, "Use only the first S seconds of each log (0: all)")
      ->capture_default_str();
  cmd->add_option("--seed", *seed, "Seed of the synthesized VIO drift")->capture_default_str();
  cmd->add_option("--only", *only,
                  "Run only the datasets whose name contains this text (for diagnosis; the "
                  "table then lists only those)");
  cmd->add_option("--dump", *dump,
                  "Also write each run's estimates under DIR/<dataset>/<method>/ (as `swarmfuse "
                  "run` does) and each log under DIR/<dataset>/log/");
  cmd->add_option("--start-heights", *start_heights,
                  "The true start heights as an oracle for the proposed and original rows: "
                  "auto (on logs without a height sensor), always, never")
      ->check(CLI::IsMember({"auto", "always", "never"}))
      ->capture_default_str();
  cmd->add_flag("--verbose", *verbose, "Print every pair's RMSE and initialization time");
  cmd->add_option("--methods", *method_list,
                  "Run only these presets (proposed, paper, ekf, vio_only; default: all)");
  cmd->callback([=, &exit_code]() {
    const fs::path root = DataRoot(*data);
    const std::vector<Method> methods = ChosenMethods(*method_list);
    std::string md = TableHeader(root, *seed, *max_s);
    const auto t0 = std::chrono::steady_clock::now();
    for (const auto& ds : Datasets(root, *max_s, *seed)) {
      if (!only->empty() && ds.name.find(*only) == std::string::npos) continue;
      fmt::print("{}: importing\n", ds.name);
      const SwarmLog log = ds.load();
      for (const auto& m : methods) {
        RunConfig config = PresetConfig(m.preset);
        if (m.preset == "proposed" || m.preset == "paper") {
          // The same start heights the EKF gets, to pick the side of the z
          // mirror that horizontal motion leaves (docs/results.md notes);
          // by default not where a height sensor resolves it.
          config.oracle.start_heights =
              *start_heights == "always" || (*start_heights == "auto" && log.heights.empty());
        }
        ProgressBar bar(fmt::format("{} / {}", ds.name, m.preset));
        const eval::ReplayResult r = RunMethod(log, config, [&](double f) { bar.Update(f); });
        bar.Finish();
        const eval::EvalReport rep = eval::Evaluate(log, r, ds.eval);
        if (!dump->empty()) {
          std::string dir_name = ds.name;
          for (char& c : dir_name) {
            if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
          }
          const fs::path dir = fs::path(*dump) / dir_name;
          if (&m == &methods.front()) io::WriteLog(log, dir / "log");
          eval::WriteResults(r, config.method, dir / m.preset);
        }
        md += TableRow(ds, m, config, rep, *verbose);
      }
    }
    md += Notes();
    md += KeptSection(*out);
    fs::create_directories(fs::path(*out).parent_path().empty() ? fs::path(".")
                                                                : fs::path(*out).parent_path());
    io::WriteFileAtomic(*out, md);
    fmt::print("wrote {} ({:.0f} s)\n", *out,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    exit_code = 0;
  });
}

}  // namespace swarmfuse::apps
