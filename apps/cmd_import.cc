// swarmfuse import <miluv|murp|mrclam> --src PATH --out DIR: converts a public
// multi-robot dataset into a swarm log (docs/datasets.md), checks that the
// written log reads back, and prints what was imported and dropped.
#include <fmt/core.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "apps/commands.h"
#include "apps/progress_bar.h"
#include "apps/provenance.h"
#include "io/importers/dataset_paths.h"
#include "io/importers/import_report.h"
#include "io/importers/miluv_importer.h"
#include "io/importers/mrclam_importer.h"
#include "io/importers/murp_importer.h"
#include "io/log_error.h"
#include "io/log_reader.h"
#include "io/log_writer.h"
#ifdef SWARMFUSE_HAVE_ROSBAG
#include "io/rosbag/rosbag_importer.h"
#endif

namespace swarmfuse::apps {
namespace {

namespace fs = std::filesystem;

struct CommonArgs {
  std::string src;
  std::string out;
  double duration = 0.0;
  bool force = false;
  bool quiet = false;
};

void AddCommonOptions(CLI::App* cmd, CommonArgs& a, const std::string& default_src) {
  cmd->add_option(
      "--src", a.src,
      fmt::format("Dataset directory (default: ${}/{})", importers::kDataRootEnv, default_src));
  cmd->add_option("--out", a.out, "Log directory to create")->required();
  cmd->add_option("--duration", a.duration, "Import only the first S seconds (0: all)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--force", a.force, "Write into --out even if it is not empty");
  cmd->add_flag("--quiet", a.quiet, "No progress bar and no summary");
}

void AddVioOptions(CLI::App* cmd, importers::VioSynthesisOptions& v, double& drift_pct) {
  cmd->add_option("--seed", v.seed, "Seed of the synthetic VIO drift")->capture_default_str();
  cmd->add_option("--vio-drift", drift_pct,
                  "Synthetic VIO position drift, % of distance travelled (RMS at the end)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--vio-drift-sqrt", v.pos_drift_m_per_sqrt_m,
                  "Position random walk in m/sqrt(m) instead of --vio-drift")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--vio-yaw-drift", v.yaw_drift_deg_per_sqrt_min,
                  "Synthetic VIO yaw random walk, deg/sqrt(min)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--vio-rate", v.rate_hz,
                  "Synthetic VIO rate in Hz, ground truth interpolated (0: at the ground-truth "
                  "times)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
}

// Writes, validates by reading back, and prints the report.
int Finish(const CommonArgs& a, importers::ImportResult& result) {
  io::WriteLog(result.log, a.out);
  io::ValidateOptions validate;
  const io::ValidationReport check = io::ValidateLog(a.out, validate);
  if (!check.ok()) {
    for (const io::LogIssue& e : check.errors)
      fmt::print(stderr, "error: {}\n", io::FormatIssue(e));
    fmt::print(stderr, "error: the written log {} does not pass validation (an importer bug)\n",
               a.out);
    return 1;
  }
  if (!a.quiet) {
    fmt::print("{}", importers::FormatImportReport(result.report, *check.summary));
    fmt::print("wrote {} (validated)\n", a.out);
  }
  return 0;
}

// Runs `import` with the shared checks, progress bar and error reporting.
void Run(const CommonArgs& a, const std::string& label, int& exit_code,
         const std::function<importers::ImportResult(const importers::ProgressFn&)>& import) {
  const fs::path out(a.out);
  if (!OutputDirUsable(out, a.force)) {
    exit_code = 1;
    return;
  }
  try {
    ProgressBar bar(label, !a.quiet);
    importers::ImportResult result =
        import([&bar](double f, const std::string& stage) { bar.Update(f, stage); });
    bar.Finish();
    exit_code = Finish(a, result);
  } catch (const io::LogError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    exit_code = 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    exit_code = 1;
  }
}

std::optional<fs::path> Src(const CommonArgs& a) {
  return a.src.empty() ? std::nullopt : std::optional<fs::path>(a.src);
}

// import rosbag: a ROS 1 bag and a topics.yaml (docs/rosbag.md).
void AddRosbagImport(CLI::App* cmd, int& exit_code) {
  struct Args {
    CommonArgs common;
    std::string bag, config;
  };
  auto a = std::make_shared<Args>();
  auto* sub =
      cmd->add_subcommand("rosbag",
                          "A ROS 1 bag: nav_msgs/Odometry VIO, ranges, detections, mocap truth "
                          "(topics named in --config, docs/rosbag.md)");
  sub->add_option("--bag", a->bag, "The .bag file")->required();
  sub->add_option("--config", a->config, "topics.yaml: which topic is which stream")->required();
  sub->add_option("--out", a->common.out, "Log directory to create")->required();
  sub->add_option("--duration", a->common.duration, "Import only the first S seconds (0: all)")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--force", a->common.force, "Write into --out even if it is not empty");
  sub->add_flag("--quiet", a->common.quiet, "No progress bar and no summary");
  sub->callback([a, &exit_code]() {
#ifdef SWARMFUSE_HAVE_ROSBAG
    Run(a->common, "import rosbag", exit_code, [&](const importers::ProgressFn& progress) {
      rosbag_io::RosbagImportOptions o;
      o.bag = a->bag;
      o.config = a->config;
      o.max_duration_s = a->common.duration;
      o.progress = progress;
      return rosbag_io::ImportRosbag(o);
    });
#else
    fmt::print(stderr,
               "error: this swarmfuse was built without ROS bag support (install the "
               "packages of scripts/install-deps.sh and reconfigure)\n");
    exit_code = 1;
#endif
  });
}

void AddMiluvImport(CLI::App* cmd, int& exit_code) {
  struct Args {
    CommonArgs common;
    importers::MiluvOptions options;
    std::string tags;
    double drift_pct = 1.0;
  };
  auto a = std::make_shared<Args>();
  auto* sub = cmd->add_subcommand("miluv", "MiLUV: 3 quadrotors, DW1000 UWB, Vicon truth");
  AddCommonOptions(sub, a->common, "miluv");
  sub->add_option("--sequence", a->options.sequence, "Sequence, when --src is the MiLUV root")
      ->capture_default_str();
  sub->add_option("--tags", a->tags, "Tag lever arms (default: config/uwb/tags.yaml)");
  sub->add_flag("--range-raw", a->options.raw_range,
                "Use the uncalibrated range_raw instead of the calibrated range");
  sub->add_flag("!--no-anchors", a->options.anchors,
                "Drop the ranges to the fixed anchors (default: the anchors are one node of the "
                "log, meta.anchors)");
  sub->add_option("--anchor-constellation", a->options.anchor_constellation,
                  "Constellation of config/uwb/anchors.yaml surveyed for the sequence")
      ->capture_default_str();
  AddVioOptions(sub, a->options.vio, a->drift_pct);
  sub->callback([a, &exit_code]() {
    Run(a->common, "import miluv", exit_code, [&](const importers::ProgressFn& progress) {
      importers::MiluvOptions o = a->options;
      o.src = importers::ResolveSource(Src(a->common), "miluv");
      o.tags_file = a->tags;
      o.vio.drift_fraction = a->drift_pct / 100.0;
      o.max_duration_s = a->common.duration;
      o.progress = progress;
      return importers::ImportMiluv(o);
    });
  });
}

void AddMurpImport(CLI::App* cmd, int& exit_code) {
  struct Args {
    CommonArgs common;
    importers::MurpOptions options;
    double drift_pct = 1.0;
  };
  auto a = std::make_shared<Args>();
  auto* sub = cmd->add_subcommand("murp", "MURP: 3 agents, 6 LinkTrack UWB antennas each, mocap");
  AddCommonOptions(sub, a->common, "murp");
  sub->add_option("--trial", a->options.trial, "Trial number (folder parsed/NN)")
      ->capture_default_str();
  sub->add_flag("--per-antenna", a->options.per_antenna,
                "One range per antenna pair with fitted lever arms, instead of the mean range");
  sub->add_flag("--both-directions", a->options.both_directions,
                "Keep B→A ranges too (near copies of A→B)");
  sub->add_option("--uwb-std", a->options.uwb_std_m,
                  fmt::format("σ of each range in m (default {} mean, {} per antenna)",
                              importers::kMurpMeanRangeStdM, importers::kMurpPairRangeStdM))
      ->check(CLI::PositiveNumber);
  sub->add_option("--calibration-trial", a->options.calibration_trial,
                  "Calibrate on this trial's ground truth, never this one's: the per-pair "
                  "range biases (mean range, to meta.yaml range_calibration) or, with "
                  "--per-antenna, the antenna lever arms")
      ->check(CLI::PositiveNumber);
  AddVioOptions(sub, a->options.vio, a->drift_pct);
  sub->callback([a, &exit_code]() {
    Run(a->common, "import murp", exit_code, [&](const importers::ProgressFn& progress) {
      importers::MurpOptions o = a->options;
      o.src = importers::ResolveSource(Src(a->common), "murp");
      o.vio.drift_fraction = a->drift_pct / 100.0;
      o.max_duration_s = a->common.duration;
      o.progress = progress;
      return importers::ImportMurp(o);
    });
  });
}

void AddMrclamImport(CLI::App* cmd, int& exit_code) {
  struct Args {
    CommonArgs common;
    importers::MrclamOptions options;
  };
  auto a = std::make_shared<Args>();
  auto* sub =
      cmd->add_subcommand("mrclam", "UTIAS MRCLAM: 5 ground robots, odometry, camera, Vicon");
  AddCommonOptions(sub, a->common, "mrclam");
  importers::MrclamOptions& o = a->options;
  sub->add_option("--sequence", o.sequence, "Dataset, when --src is the MRCLAM root")
      ->capture_default_str();
  sub->add_flag("--range-as-uwb", o.range_as_uwb,
                "Also write each robot-to-robot camera range as a UWB range");
  sub->add_option("--range-sigma", o.noise.range_sigma_m,
                  "Camera range σ at zero range, m (σ_r = this + per-m · r)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--range-sigma-per-m", o.noise.range_sigma_per_m,
                  "Growth of the range σ with range, m per m")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--bearing-sigma", o.noise.bearing_sigma_rad, "Camera bearing σ, rad")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--z-sigma", o.noise.z_sigma_m, "σ of a detection's z (planar robots), m")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--vio-rate", o.vio_rate_hz,
                  "Odometry output rate limit in Hz (0: every odometry row)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->callback([a, &exit_code]() {
    Run(a->common, "import mrclam", exit_code, [&](const importers::ProgressFn& progress) {
      importers::MrclamOptions o = a->options;
      o.src = importers::ResolveSource(Src(a->common), "mrclam");
      o.max_duration_s = a->common.duration;
      o.progress = progress;
      return importers::ImportMrclam(o);
    });
  });
}

}  // namespace

void AddImportCommand(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("import",
                                 "Convert a public multi-robot dataset into a swarm log "
                                 "(see docs/datasets.md)");
  cmd->require_subcommand(1);
  AddMiluvImport(cmd, exit_code);
  AddMurpImport(cmd, exit_code);
  AddMrclamImport(cmd, exit_code);
  AddRosbagImport(cmd, exit_code);
}

}  // namespace swarmfuse::apps
