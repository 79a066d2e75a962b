#include "tests/fuzz/log_template.h"

#include <cmath>
#include <map>

#include "io/csv_reader.h"
#include "io/log_format.h"
#include "io/log_writer.h"
#include "tests/fuzz/fuzz_checks.h"

namespace swarmfuse::fuzz {
namespace fs = std::filesystem;

SwarmLog TemplateLog() {
  SwarmLog log;
  LogMeta& m = log.meta;
  m.drones = {0, 1};
  m.antennas[1] = {Eigen::Vector3d(0, 0, 0.1), Eigen::Vector3d(0.1, 0, 0)};
  m.range_calibration[{0, 1}] = {0.1, 1.0};
  m.camera = CameraModel{};
  m.camera->p_body_camera = Eigen::Vector3d(0.1, 0, 0);
  m.camera->q_body_camera = Eigen::Quaterniond(0.5, -0.5, 0.5, -0.5);
  m.noise.uwb_std_m = 0.1;
  m.provenance.kind = "simulated";
  m.provenance.scenario = "fuzz_template";
  m.provenance.seed = 1;
  // Drone 0 flies along x, drone 1 along y from (3, 0, 1); drone 1's VIO
  // frame is yawed by 0.5 rad and shifted.
  const Eigen::Quaterniond vio_yaw(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()));
  for (int k = 0; k <= 20; ++k) {
    const double t = 0.1 * k;
    const Eigen::Vector3d p[2] = {Eigen::Vector3d(t, 0, 1), Eigen::Vector3d(3, 0.8 * t, 1.2)};
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.2 * t, Eigen::Vector3d::UnitZ()));
    for (int d = 0; d < 2; ++d) {
      log.groundtruth.push_back({t, d, p[d], q});
      VioSample v;
      v.t = t;
      v.drone = d;
      v.p = d == 0 ? p[0] : Eigen::Vector3d(vio_yaw * p[1] + Eigen::Vector3d(1, 2, 0));
      v.q = d == 0 ? q : vio_yaw * q;
      v.v =
          d == 0 ? Eigen::Vector3d(1, 0, 0) : Eigen::Vector3d(vio_yaw * Eigen::Vector3d(0, 0.8, 0));
      log.vio.push_back(v);
    }
    {
      UwbRange r;
      r.t = t;
      r.from = k % 2 ? 0 : 1;
      r.to = 1 - r.from;
      r.range_m = (p[0] - p[1]).norm() + 0.1;
      r.std_m = k % 4 == 1 ? kUnknown : 0.1;
      r.power_dbm = -80;
      r.from_antenna = r.from == 1 ? k / 2 % 2 : 0;
      log.uwb.push_back(r);
    }
    if (k % 2 == 0 && k < 20) {  // inside the VIO span, also in the camera frame
      Detection det;
      det.t = t + 0.01;
      det.observer = 0;
      det.target = k % 4 == 2 ? 1 : kAnonymousDrone;
      det.p = q.inverse() * (p[1] - p[0]);
      det.cov = Eigen::Matrix3d::Identity() * 0.01;
      if (k % 4 == 0) det.bbox = BoundingBox{300, 220, 40, 20};
      log.detections.push_back(det);
    }
  }
  return log;
}

namespace {

// The template's files as text, written once by the log writer.
const std::map<std::string, std::string>& TemplateFiles() {
  static const std::map<std::string, std::string> files = [] {
    const fs::path dir = ScratchDir() / "template";
    io::WriteLog(TemplateLog(), dir);
    std::map<std::string, std::string> out;
    for (const char* f :
         {io::kMetaFile, io::kVioFile, io::kUwbFile, io::kDetectionsFile, io::kGroundTruthFile}) {
      out[f] = io::ReadFileText(dir / f).value_or("");
    }
    return out;
  }();
  return files;
}

}  // namespace

void WriteTemplateLog(const fs::path& dir) {
  for (const auto& [file, text] : TemplateFiles()) WriteText(dir / file, text);
}

void WriteTemplateFile(const fs::path& dir, const std::string& file) {
  WriteText(dir / file, TemplateFiles().at(file));
}

}  // namespace swarmfuse::fuzz
