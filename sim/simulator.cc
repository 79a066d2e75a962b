#include "sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "core/version.h"
#include "sim/detection_model.h"
#include "sim/uwb_model.h"
#include "sim/vio_model.h"

namespace swarmfuse::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Reports progress about a hundred times over a run of known total work.
class Progress {
 public:
  Progress(const ProgressCallback& cb, double total) : cb_(cb), total_(std::max(total, 1.0)) {}
  void Add(double work) {
    done_ += work;
    const int percent = static_cast<int>(100.0 * done_ / total_);
    if (cb_ && percent != last_) {
      last_ = percent;
      cb_(std::min(1.0, done_ / total_));
    }
  }

 private:
  const ProgressCallback& cb_;
  double total_, done_ = 0.0;
  int last_ = -1;
};

// Number of samples k/rate for k = 0, 1, … that fall in [0, duration].
int64_t SampleCount(double duration, double rate) {
  return static_cast<int64_t>(std::floor(duration * rate + 1e-9)) + 1;
}

GroundTruthSample ToGroundTruth(DroneId id, double t, const DroneState& s) {
  GroundTruthSample g;
  g.t = t;
  g.drone = id;
  g.p = s.p;
  g.q = s.q;
  return g;
}

// The log's description of the drones and their sensors.
void FillMeta(const std::vector<DroneId>& ids, const UwbModel& uwb, const DetectionModel& det,
              const SensorOptions& so, uint64_t seed, const std::string& scenario_name,
              LogMeta& meta) {
  meta.drones = ids;
  std::sort(meta.drones.begin(), meta.drones.end());
  for (DroneId id : meta.drones) meta.antennas[id] = uwb.Antennas(id);
  // The camera is part of the drone even when detections are off; a reader
  // needs it for detection_frame = camera.
  meta.camera = det.camera();
  meta.detection_frame = so.detection.output_frame;
  meta.noise.uwb_std_m = so.uwb.noise_std_m;
  meta.noise.uwb_outlier_rate = so.uwb.outlier_rate;
  meta.noise.vio_pos_drift_per_m = so.vio.pos_drift_m_per_sqrt_m;
  meta.noise.vio_yaw_drift_rad_per_s = so.vio.yaw_drift_deg_per_sqrt_min * kDeg / std::sqrt(60.0);
  meta.noise.det_bearing_px = so.detection.bearing_std_px;
  meta.noise.det_depth_coeff =
      so.detection.disparity_std_px / (so.detection.focal_px * so.detection.baseline_m);
  meta.provenance.kind = "simulated";
  meta.provenance.scenario = scenario_name;
  meta.provenance.seed = seed;
  meta.provenance.software_version = kVersion;
}

// Pairs (indices into ids) in id order; their TDMA slots follow this order.
std::vector<std::pair<size_t, size_t>> PairsInIdOrder(const std::vector<DroneId>& ids) {
  const size_t n = ids.size();
  std::vector<std::pair<size_t, size_t>> pairs;
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      pairs.emplace_back(ids[i] < ids[j] ? i : j, ids[i] < ids[j] ? j : i);
    }
  }
  std::sort(pairs.begin(), pairs.end(), [&](const auto& a, const auto& b) {
    return std::make_pair(ids[a.first], ids[a.second]) <
           std::make_pair(ids[b.first], ids[b.second]);
  });
  return pairs;
}

// VIO, from the exact states at the VIO rate, interleaved by sample.
void SimulateVio(const Flight& flight, const VioDriftOptions& vio, double vio_rate, int64_t n_vio,
                 uint64_t seed, Progress& progress, std::vector<VioSample>& out) {
  const size_t n = flight.size();
  const std::vector<DroneId>& ids = flight.ids();
  std::vector<VioTrack> tracks(n);
  for (size_t i = 0; i < n; ++i) {
    std::vector<GroundTruthSample> truth(n_vio);
    std::vector<Eigen::Vector3d> vel(n_vio);
    for (int64_t k = 0; k < n_vio; ++k) {
      const double t = k / vio_rate;
      const DroneState s = flight.State(i, t);
      truth[k] = ToGroundTruth(ids[i], t, s);
      vel[k] = s.v;
    }
    tracks[i] = SynthesizeVioFromStates(ids[i], truth, vel, vio, seed);
  }
  out.reserve(n_vio * n);
  for (int64_t k = 0; k < n_vio; ++k) {
    for (size_t i = 0; i < n; ++i) out.push_back(tracks[i].samples[k]);
    progress.Add(1);
  }
}

// UWB: each frame ranges every pair once, in consecutive TDMA slots. The
// initiator alternates between frames; antenna pairs take turns.
void SimulateUwb(const Flight& flight, const std::vector<std::pair<size_t, size_t>>& pairs,
                 const UwbOptions& o, int64_t n_frames, UwbModel& uwb, Progress& progress,
                 std::vector<UwbRange>& out) {
  const std::vector<DroneId>& ids = flight.ids();
  const double period = 1.0 / o.rate_hz;
  for (int64_t f = 0; f < n_frames; ++f) {
    for (size_t p = 0; p < pairs.size(); ++p) {
      const double t = f * period + (p + 0.5) * period / pairs.size();
      const auto [a, b] = f % 2 == 0 ? pairs[p] : std::make_pair(pairs[p].second, pairs[p].first);
      const DroneState sa = flight.State(a, t), sb = flight.State(b, t);
      const auto& arms_a = uwb.Antennas(ids[a]);
      const auto& arms_b = uwb.Antennas(ids[b]);
      const int64_t combo = f / 2 % static_cast<int64_t>(arms_a.size() * arms_b.size());
      const int ia = static_cast<int>(combo % arms_a.size());
      const int ib = static_cast<int>(combo / arms_a.size());
      const Eigen::Vector3d pa = sa.p + sa.q * arms_a[ia];
      const Eigen::Vector3d pb = sb.p + sb.q * arms_b[ib];
      const UwbModel::Measurement m = uwb.Measure(ids[a], ids[b], (pa - pb).norm(), t);
      if (!m.received) continue;
      UwbRange r;
      r.t = t;
      r.from = ids[a];
      r.to = ids[b];
      r.range_m = m.range_m;
      r.std_m = o.noise_std_m;
      r.power_dbm = m.power_dbm;
      r.from_antenna = ia;
      r.to_antenna = ib;
      out.push_back(r);
    }
    progress.Add(1);
  }
}

}  // namespace

SwarmLog Simulate(const Flight& flight, const SensorOptions& so, uint64_t seed,
                  const std::string& scenario_name, const ProgressCallback& progress_cb) {
  if (!(so.groundtruth_rate_hz > 0.0)) {
    throw std::invalid_argument("SensorOptions: groundtruth_rate_hz must be > 0");
  }
  const size_t n = flight.size();
  const std::vector<DroneId>& ids = flight.ids();
  UwbModel uwb(so.uwb, seed);
  DetectionModel det(so.detection, seed);
  const double vio_rate = so.vio.rate_hz > 0.0 ? so.vio.rate_hz : so.groundtruth_rate_hz;

  SwarmLog log;
  FillMeta(ids, uwb, det, so, seed, scenario_name, log.meta);
  const std::vector<std::pair<size_t, size_t>> pairs = PairsInIdOrder(ids);
  if (so.uwb.enabled) {
    for (const auto& [i, j] : pairs) {
      log.meta.range_calibration[PairKey(ids[i], ids[j])] = uwb.Calibration(ids[i], ids[j]);
    }
  }

  // Every sensor stops at the last VIO sample, so that each detection has VIO
  // around it (needed to store it in the camera frame).
  const int64_t n_vio = SampleCount(flight.duration(), vio_rate);
  const double t_end = (n_vio - 1) / vio_rate;
  const int64_t n_gt = SampleCount(t_end, so.groundtruth_rate_hz);
  const int64_t n_frames =
      so.uwb.enabled && !pairs.empty() ? SampleCount(t_end, so.uwb.rate_hz) - 1 : 0;
  const int64_t n_images =
      so.detection.enabled && n > 1 ? SampleCount(t_end, so.detection.rate_hz) : 0;
  Progress progress(progress_cb, static_cast<double>(n_gt + n_vio + n_frames + n_images));

  log.groundtruth.reserve(n_gt * n);
  for (int64_t k = 0; k < n_gt; ++k) {
    const double t = k / so.groundtruth_rate_hz;
    for (size_t i = 0; i < n; ++i)
      log.groundtruth.push_back(ToGroundTruth(ids[i], t, flight.State(i, t)));
    progress.Add(1);
  }
  SimulateVio(flight, so.vio, vio_rate, n_vio, seed, progress, log.vio);
  SimulateUwb(flight, pairs, so.uwb, n_frames, uwb, progress, log.uwb);

  // Detections: all drones take an image at the same instants.
  std::vector<DroneState> states(n);
  for (int64_t k = 0; k < n_images; ++k) {
    const double t = k / so.detection.rate_hz;
    for (size_t i = 0; i < n; ++i) states[i] = flight.State(i, t);
    for (size_t i = 0; i < n; ++i) {
      for (Detection& d : det.Observe(t, i, ids, states)) log.detections.push_back(std::move(d));
    }
    progress.Add(1);
  }
  return log;
}

SwarmLog Simulate(const Scenario& scenario, uint64_t seed, const ProgressCallback& progress) {
  return Simulate(PlanFlight(scenario), scenario.sensors, seed, scenario.name, progress);
}

SwarmLog SimulateScenario(const std::string& name_or_yaml_path, uint64_t seed,
                          const ProgressCallback& progress) {
  return Simulate(LoadScenario(name_or_yaml_path), seed, progress);
}

}  // namespace swarmfuse::sim
