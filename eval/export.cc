#include "eval/export.h"

#include <fmt/format.h>

#include <cmath>
#include <map>

#include "io/atomic_file.h"

namespace swarmfuse::eval {
namespace fs = std::filesystem;

std::string TumLine(Time t, const Pose4& pose) {
  const Eigen::Vector3d& p = pose.p();
  return fmt::format("{} {} {} {} 0 0 {} {}", t, p.x(), p.y(), p.z(), std::sin(0.5 * pose.yaw()),
                     std::cos(0.5 * pose.yaw()));
}

std::string KittiLine(const Pose4& pose) {
  const Eigen::Matrix3d R = pose.R();
  const Eigen::Vector3d& p = pose.p();
  return fmt::format("{} {} {} {} {} {} {} {} {} {} {} {}", R(0, 0), R(0, 1), R(0, 2), p.x(),
                     R(1, 0), R(1, 1), R(1, 2), p.y(), R(2, 0), R(2, 1), R(2, 2), p.z());
}

namespace {

void WriteTrajectory(const std::vector<const ScoredSample*>& samples, TrajectoryFormat format,
                     bool truth, const fs::path& path) {
  io::AtomicFile file(path);
  for (const ScoredSample* s : samples) {
    const Pose4& pose = truth ? *s->truth : s->estimate;
    file.out().print("{}\n",
                     format == TrajectoryFormat::kTum ? TumLine(s->t, pose) : KittiLine(pose));
  }
  file.Commit();
}

void WriteTimes(const std::vector<const ScoredSample*>& samples, const fs::path& path) {
  io::AtomicFile file(path);
  for (const ScoredSample* s : samples) file.out().print("{}\n", s->t);
  file.Commit();
}

}  // namespace

std::vector<ExportedPair> ExportTrajectories(const std::vector<ScoredSample>& samples,
                                             RelativeEstimate::Kind stream, TrajectoryFormat format,
                                             const fs::path& dir) {
  std::map<std::pair<DroneId, DroneId>, std::vector<const ScoredSample*>> by_pair;
  for (const ScoredSample& s : samples) {
    if (s.kind == stream) by_pair[{s.observer, s.target}].push_back(&s);
  }
  fs::create_directories(dir);
  const char* ext = format == TrajectoryFormat::kTum ? "tum" : "kitti";
  std::vector<ExportedPair> out;
  for (const auto& [key, v] : by_pair) {
    ExportedPair p;
    p.observer = key.first;
    p.target = key.second;
    p.n = v.size();
    p.estimate_file = fmt::format("est_{}_{}.{}", p.observer, p.target, ext);
    WriteTrajectory(v, format, false, dir / p.estimate_file);
    if (v.front()->truth) {
      p.truth_file = fmt::format("gt_{}_{}.{}", p.observer, p.target, ext);
      WriteTrajectory(v, format, true, dir / p.truth_file);
    }
    if (format == TrajectoryFormat::kKitti) {
      p.times_file = fmt::format("times_{}_{}.txt", p.observer, p.target);
      WriteTimes(v, dir / p.times_file);
    }
    out.push_back(p);
  }
  io::AtomicFile index(dir / "pairs.csv");
  index.out().print("observer,target,stream,n,estimate,truth,times\n");
  for (const ExportedPair& p : out) {
    index.out().print("{},{},{},{},{},{},{}\n", p.observer, p.target, StreamName(stream), p.n,
                      p.estimate_file, p.truth_file, p.times_file);
  }
  index.Commit();
  return out;
}

}  // namespace swarmfuse::eval
