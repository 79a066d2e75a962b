// A small log using every stream and every optional field, for the io tests.
#ifndef SWARMFUSE_IO_TESTING_LOG_H_
#define SWARMFUSE_IO_TESTING_LOG_H_

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>

#include "core/swarm_log.h"
#include "core/version.h"

namespace swarmfuse::io::testing {

// Values with long mantissas so any lossy formatting shows up.
inline SwarmLog MakeFullLog(uint32_t seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SwarmLog log;
  LogMeta& m = log.meta;
  m.drones = {0, 1, 5};
  m.antennas[0] = {Eigen::Vector3d(0.1, 0.0, 0.05)};
  m.antennas[5] = {Eigen::Vector3d(0.1 / 3, -0.2, 0.0), Eigen::Vector3d(-0.1, 0.2, 1e-17)};
  m.range_calibration[{0, 1}] = {0.123456789012345, 1.0 + 1e-9};
  m.range_calibration[{5, 0}] = {-0.05, 0.99};
  CameraModel cam;
  cam.fx = 431.123456789;
  cam.cy = 241.5;
  cam.p_body_camera = Eigen::Vector3d(0.1, 0.02, -0.03);
  cam.q_body_camera = Eigen::Quaterniond(0.5, -0.5, 0.5, -0.5);  // z forward, x right, y down
  m.camera = cam;
  m.noise.uwb_std_m = 0.1;
  m.noise.vio_yaw_drift_rad_per_s = 1.0 / 3000;
  m.noise.det_bearing_px = 2.0 / 3;
  m.provenance.kind = "simulated";
  m.provenance.scenario = "test: \"quoted\", 'odd' name";
  m.provenance.seed = 18446744073709551615ull;
  m.provenance.software_version = kVersion;
  m.provenance.notes = "yes";  // a YAML boolean-looking string

  for (int k = 0; k < 40; ++k) {
    const double t = 0.05 * k + 1e-7 * u(rng);
    for (DroneId id : m.drones) {
      VioSample v;
      v.t = t;
      v.drone = id;
      v.p = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 10;
      v.q = Eigen::Quaterniond(Eigen::AngleAxisd(3 * u(rng), Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(0.3 * u(rng), Eigen::Vector3d::UnitX()));
      v.v = Eigen::Vector3d(u(rng), u(rng), u(rng));
      log.vio.push_back(v);
      GroundTruthSample g;
      g.t = t;
      g.drone = id;
      g.p = v.p * M_PI;
      g.q = v.q;
      log.groundtruth.push_back(g);
    }
    UwbRange r;
    r.t = t + 0.01;
    r.from = m.drones[k % 3];
    r.to = m.drones[(k + 1) % 3];
    r.range_m = 5 + u(rng);
    r.std_m = k % 2 ? 0.1 + 0.01 * u(rng) : kUnknown;
    r.power_dbm = k % 3 ? -80 + u(rng) : kUnknown;
    r.from_antenna = r.from == 5 ? k % 2 : 0;
    log.uwb.push_back(r);

    Detection d;
    d.t = t + 0.02;
    d.observer = m.drones[k % 3];
    d.target = k % 4 == 0 ? kAnonymousDrone : m.drones[(k + 2) % 3];
    d.p = Eigen::Vector3d(3 + u(rng), u(rng), u(rng));
    const Eigen::Matrix3d A = Eigen::Matrix3d::Random() * 0.1;
    const Eigen::Matrix3d C = A * A.transpose() + 0.01 * Eigen::Matrix3d::Identity();
    d.cov = 0.5 * (C + C.transpose());  // exactly symmetric: the file holds the upper triangle
    if (k % 2) d.bbox = BoundingBox{100 + u(rng), 200.5, 30 + u(rng), 20.25};
    log.detections.push_back(d);
  }
  return log;
}

// A fresh, empty directory under the temp dir; the pid keeps concurrent runs
// of the tests (several build trees) apart.
inline std::filesystem::path FreshDir(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("swarmfuse_io_test_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  return dir;
}

}  // namespace swarmfuse::io::testing

#endif  // SWARMFUSE_IO_TESTING_LOG_H_
