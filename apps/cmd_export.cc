// swarmfuse export --log L --results R --format tum|kitti|rosbag --out DIR:
// the estimates of a run, with the relative ground truth at the same stamps,
// in the formats evo and ROS read (docs/eval.md "Export for evo",
// docs/rosbag.md).
#include <fmt/core.h>

#include <filesystem>
#include <memory>
#include <string>

#include "apps/commands.h"
#include "apps/provenance.h"
#include "eval/error_detail.h"
#include "eval/export.h"
#include "eval/results_io.h"
#include "eval/samples.h"
#include "io/log_reader.h"
#ifdef SWARMFUSE_HAVE_ROSBAG
#include "io/rosbag/odometry_bag.h"
#endif

namespace swarmfuse::apps {
namespace {

namespace fs = std::filesystem;

struct ExportArgs {
  std::string log, results, format, out, stream = "realtime";
  double settle = 0.0, stamp_offset = 0.0;
  bool force = false;
};

#ifdef SWARMFUSE_HAVE_ROSBAG
std::string TopicOf(DroneId k, const std::string& what, DroneId i) {
  return fmt::format("/swarmfuse/drone_{}/{}/drone_{}", k, what, i);
}

// One topic per pair for the estimates, one for the truth at the same stamps.
void WriteBag(const std::vector<eval::ScoredSample>& samples, RelativeEstimate::Kind stream,
              const ExportArgs& a) {
  std::map<std::pair<DroneId, DroneId>,
           std::pair<rosbag_io::OdometryTrack, rosbag_io::OdometryTrack>>
      tracks;
  for (const eval::ScoredSample& s : samples) {
    if (s.kind != stream) continue;
    auto& [est, gt] = tracks[{s.observer, s.target}];
    if (est.topic.empty()) {
      const std::string frame = fmt::format("drone_{}/yaw_aligned", s.observer);
      const std::string child = fmt::format("drone_{}/yaw_aligned", s.target);
      est = {
          TopicOf(s.observer, std::string(eval::StreamName(stream)), s.target), frame, child, {}};
      gt = {TopicOf(s.observer, "truth", s.target), frame, child, {}};
    }
    est.poses.push_back({s.t, s.estimate, s.covariance});
    if (s.truth) gt.poses.push_back({s.t, *s.truth, std::nullopt});
  }
  std::vector<rosbag_io::OdometryTrack> all;
  for (auto& [key, t] : tracks) {
    all.push_back(std::move(t.first));
    if (!t.second.poses.empty()) all.push_back(std::move(t.second));
  }
  const fs::path bag = fs::path(a.out) / "estimates.bag";
  rosbag_io::WriteOdometryBag(bag, all, a.stamp_offset);
  fmt::print("wrote {} ({} topics, nav_msgs/Odometry)\n", bag.string(), all.size());
  if (!all.empty()) {
    fmt::print("  evo_ape bag {} {} {} -r trans_part\n", bag.string(),
               TopicOf(samples.front().observer, "truth", samples.front().target),
               TopicOf(samples.front().observer, std::string(eval::StreamName(stream)),
                       samples.front().target));
  }
}
#endif

void PrintTrajectoryIndex(const std::vector<eval::ExportedPair>& pairs,
                          const std::vector<eval::ScoredSample>& samples,
                          const std::vector<DroneId>& drones, RelativeEstimate::Kind stream,
                          const ExportArgs& a) {
  const bool scored = !samples.empty() && samples.front().truth;
  const eval::EvalDetail detail =
      scored ? eval::EvaluateDetail(samples, drones, 1.0) : eval::EvalDetail{};
  fmt::print("{:>8} {:>6} {:>8} {:>10}  files in {}\n", "observer", "target", "samples", "APE [m]",
             a.out);
  for (const eval::ExportedPair& p : pairs) {
    std::string ape = "–";
    for (const eval::PairDetail& d : detail.pairs) {
      if (d.observer != p.observer || d.target != p.target) continue;
      const auto& s = stream == RelativeEstimate::Kind::kSolve ? d.solve : d.realtime;
      ape = fmt::format("{:.4f}", s.ape_pos_m.rmse);
    }
    fmt::print("{:>8} {:>6} {:>8} {:>10}  {} {} {}\n", p.observer, p.target, p.n, ape,
               p.estimate_file, p.truth_file, p.times_file);
  }
}

int RunExport(const ExportArgs& a) {
  const fs::path out(a.out);
  if (!OutputDirUsable(out, a.force)) return 1;
  const SwarmLog log = io::ReadLog(a.log);
  const eval::ReplayResult r = eval::ReadResults(a.results);
  eval::EvalOptions opts;
  opts.settle_s = a.settle;
  const bool scored = !log.groundtruth.empty();
  if (!scored) {
    fmt::print(stderr, "warning: {} has no ground truth: exporting the estimates alone\n", a.log);
  }
  const auto samples = scored ? eval::ScoredSamples(log, r, opts) : eval::UnscoredSamples(r, opts);
  const auto stream =
      a.stream == "solve" ? RelativeEstimate::Kind::kSolve : RelativeEstimate::Kind::kPrediction;
  fs::create_directories(out);
  if (a.format == "rosbag") {
#ifdef SWARMFUSE_HAVE_ROSBAG
    WriteBag(samples, stream, a);
    return 0;
#else
    fmt::print(stderr,
               "error: this swarmfuse was built without ROS bag support (install the "
               "packages of scripts/install-deps.sh and reconfigure)\n");
    return 1;
#endif
  }
  const auto format =
      a.format == "kitti" ? eval::TrajectoryFormat::kKitti : eval::TrajectoryFormat::kTum;
  const auto pairs = eval::ExportTrajectories(samples, stream, format, out);
  PrintTrajectoryIndex(pairs, samples, log.meta.drones, stream, a);
  if (!pairs.empty() && !pairs.front().truth_file.empty() &&
      format == eval::TrajectoryFormat::kTum) {
    const fs::path d(a.out);
    fmt::print("evo: evo_ape tum {} {} -r trans_part   (docs/eval.md)\n",
               (d / pairs.front().truth_file).string(), (d / pairs.front().estimate_file).string());
  }
  return 0;
}

}  // namespace

void AddExportCommand(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "export",
      "Write a run's relative trajectories and their truth for evo (TUM, KITTI) or ROS "
      "(bag of nav_msgs/Odometry)");
  auto a = std::make_shared<ExportArgs>();
  cmd->add_option("--log", a->log, "Swarm log directory")->required();
  cmd->add_option("--results", a->results, "Results directory of `swarmfuse run`")->required();
  cmd->add_option("--format", a->format, "tum, kitti or rosbag")
      ->required()
      ->check(CLI::IsMember({"tum", "kitti", "rosbag"}));
  cmd->add_option("--out", a->out, "Directory to write")->required();
  cmd->add_option("--stream", a->stream,
                  "realtime (the 100 Hz predictions) or solve (the solve outputs)")
      ->check(CLI::IsMember({"realtime", "solve"}))
      ->capture_default_str();
  cmd->add_option("--settle", a->settle,
                  "Skip this many seconds after each initialization (as "
                  "eval --settle)")
      ->capture_default_str();
  cmd->add_option("--stamp-offset", a->stamp_offset,
                  "rosbag: add this to every stamp, s (e.g. the time origin import rosbag "
                  "subtracted, from the log's meta.yaml notes)")
      ->capture_default_str();
  cmd->add_flag("--force", a->force, "Write into --out even if it is not empty");
  cmd->callback([a, &exit_code]() { exit_code = RunExport(*a); });
}

}  // namespace swarmfuse::apps
