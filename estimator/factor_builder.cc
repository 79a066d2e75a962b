#include "estimator/factor_builder.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "factors/stacked_factor.h"

namespace swarmfuse {
namespace {

// Keeps at most `n` measurements per drone pair, evenly spread over time and
// always including the newest.
template <typename M, typename PairOf>
std::vector<M> SubsampleBy(std::vector<M> all, int n, PairOf pair_of) {
  if (n <= 0) return {};
  std::map<std::pair<DroneId, DroneId>, std::vector<M>> by_pair;
  for (auto& m : all) by_pair[pair_of(m)].push_back(std::move(m));
  std::vector<M> out;
  for (auto& [p, list] : by_pair) {
    std::stable_sort(list.begin(), list.end(), [](const M& a, const M& b) { return a.t < b.t; });
    const int k = static_cast<int>(list.size());
    if (k <= n) {
      out.insert(out.end(), list.begin(), list.end());
      continue;
    }
    for (int i = 0; i < n; ++i) {
      // Indices k−1, k−1−step, ...: the newest always survives.
      const int idx =
          k - 1 - static_cast<int>(std::llround(i * (k - 1) / double(std::max(1, n - 1))));
      out.push_back(list[std::clamp(idx, 0, k - 1)]);
    }
  }
  return out;
}

// The measurements of `all` at most max_age old at tf, subsampled.
template <typename M, typename PairOf>
std::vector<M> Subsample(std::vector<M> all, Time tf, double max_age, int n, PairOf pair_of) {
  std::vector<M> fresh;
  for (auto& m : all) {
    if (tf - m.t <= max_age) fresh.push_back(m);
  }
  return SubsampleBy(std::move(fresh), n, pair_of);
}

}  // namespace

FactorBuilder::FactorBuilder(DroneId self, FactorOptions options,
                             HoverPruningOptions::RangePolicy range_policy,
                             SlidingWindowGraph& graph, Window& window, const DroneStates& drones,
                             const FrameBuilder& frames)
    : self_(self),
      options_(std::move(options)),
      range_policy_(range_policy),
      graph_(graph),
      window_(window),
      drones_(drones),
      frames_(frames),
      heights_(options_.height),
      uwb_part_loss_(MakeLoss(options_.uwb_loss)),
      detection_part_loss_(MakeLoss(options_.detection_loss)) {
  ValidateVioNoiseOptions(options_.vio_noise);
  if (options_.uwb_loss_long_only && !options_.stack_measurements &&
      options_.uwb_loss.kind != LossKind::kNone) {
    throw std::invalid_argument(
        "estimator.uwb_loss_long_only needs estimator.stack_measurements: a range's own "
        "Ceres block takes its loss on both sides (a Ceres loss cannot see the residual's sign)");
  }
  graph_.OnFactorRemoved([this](FactorId, const FactorInfo& info) {
    for (MeasurementId m : *info.measurements) rows_.erase(m);
  });
}

void FactorBuilder::Collect(const Frame& frame) {
  heights_.Add(frame.heights, frames_);
  if (!options_.use_intermediate_measurements) return;
  interval_ranges_.insert(interval_ranges_.end(), frame.ranges.begin(), frame.ranges.end());
  interval_detections_.insert(interval_detections_.end(), frame.detections.begin(),
                              frame.detections.end());
}

std::pair<std::vector<UwbRange>, std::vector<Detection>> FactorBuilder::TakeForKeyframe(
    Frame frame) {
  if (!options_.use_intermediate_measurements) {
    return {std::move(frame.ranges), std::move(frame.detections)};
  }
  const double age = options_.max_measurement_age_s;
  auto ranges = Subsample(std::move(interval_ranges_), frame.t, age, options_.max_ranges_per_pair,
                          [](const UwbRange& r) {
                            return std::make_pair(std::min(r.from, r.to), std::max(r.from, r.to));
                          });
  auto dets =
      Subsample(std::move(interval_detections_), frame.t, age, options_.max_detections_per_pair,
                [](const Detection& d) { return std::make_pair(d.observer, d.target); });
  interval_ranges_.clear();
  interval_detections_.clear();
  return {std::move(ranges), std::move(dets)};
}

Eigen::Vector3d FactorBuilder::Antenna(DroneId d, int index) const {
  auto it = options_.antennas.find(d);
  if (it == options_.antennas.end() || index < 0 || index >= static_cast<int>(it->second.size())) {
    return Eigen::Vector3d::Zero();
  }
  return it->second[index];
}

double FactorBuilder::RangeBias(DroneId a, DroneId b, double raw, double* scaled) const {
  auto it = options_.range_calibration.find({a, b});
  if (it == options_.range_calibration.end()) it = options_.range_calibration.find({b, a});
  if (it == options_.range_calibration.end()) {
    *scaled = raw;
    return 0.0;
  }
  *scaled = it->second.scale * raw;
  return it->second.bias_m;
}

std::pair<Pose4, Eigen::Matrix3d> FactorBuilder::MotionTo(const Keyframe& kf, DroneId d,
                                                          Time t) const {
  const VioSample& anchor = window_.anchor(kf.var.at(d)).vio;
  auto s = frames_.VioAt(d, t);
  const VioSample& at = s ? *s : kf.vio.at(d);
  return {Between(ToPose4(anchor), ToPose4(at)), YawAlignedFromBody(at.q)};
}

RangeObservation FactorBuilder::Calibrated(const Keyframe& kf, const UwbRange& r) const {
  RangeObservation m;
  m.i = r.from;
  m.j = r.to;
  m.bias_m = RangeBias(r.from, r.to, r.range_m, &m.range_m);
  m.sigma_m = std::isfinite(r.std_m) && r.std_m > 0 ? r.std_m : options_.uwb_sigma_m;
  const auto [da, Ra] = MotionTo(kf, r.from, r.t);
  const auto [db, Rb] = MotionTo(kf, r.to, r.t);
  m.arm_i = da.TransformFrom(Ra * Antenna(r.from, r.from_antenna));
  m.arm_j = db.TransformFrom(Rb * Antenna(r.to, r.to_antenna));
  return m;
}

DetectionObservation FactorBuilder::MovedOnto(const Keyframe& kf, const Detection& d) const {
  return MovedBy(d, MotionTo(kf, d.observer, d.t).first, MotionTo(kf, d.target, d.t).first.p());
}

DetectionObservation FactorBuilder::MovedBy(const Detection& d, const Pose4& dobs,
                                            const Eigen::Vector3d& target_delta) {
  DetectionObservation m;
  m.observer = d.observer;
  m.target = d.target;
  m.target_delta = target_delta;
  // Observer at t, in its variable's yaw frame: z' = δp + R(δψ)·z.
  const Eigen::Matrix3d R = dobs.R();
  m.z = dobs.p() + R * d.p;
  m.covariance = R * d.cov * R.transpose();
  m.sensor_offset.setZero();
  return m;
}

void FactorBuilder::MoveLateDetectionOnto(Keyframe& kf, const Detection& d,
                                          const Pose4& observer_vio, const Pose4& target_vio) {
  const auto motion = [&](DroneId drone, const Pose4& vio) {
    return Between(ToPose4(window_.anchor(kf.var.at(drone)).vio), vio);
  };
  DetectionObservation m =
      MovedBy(d, motion(d.observer, observer_vio), motion(d.target, target_vio).p());
  m.id = next_measurement_++;
  kf.detections.push_back(m);
}

void FactorBuilder::MoveOnto(Keyframe& kf, const std::vector<UwbRange>& ranges,
                             const std::vector<Detection>& detections) {
  // Blocks these measurements would make without pruning: one per
  // measurement, or with stacking one per drone pair.
  std::set<std::pair<DroneId, DroneId>> unpruned_pairs;
  auto count_unpruned = [&](DroneId a, DroneId b) {
    if (options_.stack_measurements) {
      unpruned_pairs.insert({std::min(a, b), std::max(a, b)});
    } else {
      ++kf.unpruned.residuals;
    }
  };
  for (const auto& r : ranges) {
    if (!kf.vio.count(r.from) || !kf.vio.count(r.to)) continue;
    RangeObservation m = Calibrated(kf, r);
    m.id = next_measurement_++;
    count_unpruned(r.from, r.to);
    if (kf.hover.at(r.from) && kf.hover.at(r.to)) {
      // Both drones hover: the range adds (almost) nothing new.
      if (range_policy_ == HoverPruningOptions::RangePolicy::kMerge) {
        // A stack between the two variables exists already: the range
        // becomes one more row of it, not a new block.
        if (options_.stack_measurements) {
          kf.ranges.push_back(m);
        } else {
          MergeRange(kf, m);
        }
      }
      continue;
    }
    kf.ranges.push_back(m);
  }
  for (const auto& d : detections) {
    if (!kf.vio.count(d.observer) || !kf.vio.count(d.target)) continue;
    DetectionObservation m = MovedOnto(kf, d);
    m.id = next_measurement_++;
    count_unpruned(d.observer, d.target);
    kf.detections.push_back(m);
  }
  kf.unpruned.residuals += static_cast<int>(unpruned_pairs.size());
  MoveHeightsOnto(kf);
}

void FactorBuilder::MoveHeightsOnto(Keyframe& kf) {
  if (!options_.height.use) return;
  for (const auto& [d, key] : kf.var) {
    // A hovering drone's variable is an earlier keyframe's: it has its height.
    if (key.keyframe != kf.id || d == self_) continue;
    const auto h = heights_.HeightAt(d, kf.t, kf.vio.at(d).p.z());
    if (!h) continue;
    HeightObservation m;
    m.id = next_measurement_++;
    m.drone = d;
    m.height_m = h->first;
    m.sigma_m = h->second;
    kf.heights.push_back(m);
  }
}

void FactorBuilder::AddHeights(Keyframe& kf) {
  // Drone k's floor in its own VIO frame, which is the estimate's frame.
  const std::optional<double> floor = heights_.Floor(self_);
  if (!floor) return;
  for (HeightObservation& m : kf.heights) {
    if (InGraph(m.id) || !Ready(m.drone)) continue;
    const VariableKey key = kf.var.at(m.drone);
    if (!graph_.HasVariable(key) || graph_.IsConstant(key)) continue;
    m.floor_m = *floor;
    graph_.AddFactor(FactorKind::kHeight, MakeHeightCost(m, options_.jacobians),
                     MakeLoss(options_.height.loss), {key}, {m.id});
  }
}

void FactorBuilder::ClearRefusals(Keyframe& kf, DroneId d) {
  for (const auto& m : kf.ranges) {
    if (m.i == d || m.j == d) kf.refused.erase(m.id);
  }
}

void FactorBuilder::MergeRange(const Keyframe& kf, const RangeObservation& m) {
  // Fold into the newest range between the same two variables: the weighted
  // mean of the corrected ranges carries the information of both.
  auto& keyframes = window_.keyframes();
  for (auto it = keyframes.rbegin(); it != keyframes.rend(); ++it) {
    for (auto& o : it->ranges) {
      const bool same = (o.i == m.i && o.j == m.j) || (o.i == m.j && o.j == m.i);
      if (!same || it->refused.count(o.id) || it->var.at(o.i) != kf.var.at(o.i) ||
          it->var.at(o.j) != kf.var.at(o.j)) {
        continue;
      }
      const double wa = 1.0 / (o.sigma_m * o.sigma_m), wb = 1.0 / (m.sigma_m * m.sigma_m);
      const double mean = (wa * (o.range_m - o.bias_m) + wb * (m.range_m - m.bias_m)) / (wa + wb);
      o.range_m = mean + o.bias_m;
      o.sigma_m = 1.0 / std::sqrt(wa + wb);
      if (const auto f = graph_.FactorOf(o.id)) {
        graph_.RemoveFactor(*f);
        AddFactors(*it, /*gate=*/false);
      }
      return;
    }
  }
}

void FactorBuilder::AddVioFactor(Keyframe& kf, DroneId d) {
  if (d == self_ || kf.hover.at(d)) return;
  const Keyframe* prev = window_.PreviousWith(kf, d);
  if (!prev) return;
  const VariableKey a = prev->var.at(d), b = kf.var.at(d);
  if (a == b || !graph_.HasVariable(a) || !graph_.HasVariable(b)) return;
  for (FactorId f : graph_.FactorsBetween(a, b)) {
    if (graph_.Factor(f).kind == FactorKind::kVioMotion) return;  // added before
  }
  const Pose4 delta = Between(ToPose4(window_.anchor(a).vio), ToPose4(window_.anchor(b).vio));
  const Matrix4 L = VioMotionSqrtInformation(delta.p().norm(), options_.vio_noise);
  graph_.AddFactor(FactorKind::kVioMotion,
                   MakeVioMotionCost(VioMotionObservation{delta, L}, options_.jacobians), nullptr,
                   {a, b});
}

void FactorBuilder::AddMeasurement(const Row& m, const VariableKey& a, const VariableKey& b) {
  const auto* range = std::get_if<RangeObservation>(&m);
  const auto* det = std::get_if<DetectionObservation>(&m);
  const MeasurementId id = range ? range->id : det->id;
  if (!options_.stack_measurements) {
    if (range) {
      graph_.AddFactor(FactorKind::kUwb, MakeUwbRangeCost(*range, options_.jacobians),
                       MakeLoss(options_.uwb_loss), {a, b}, {id});
    } else {
      graph_.AddFactor(FactorKind::kDetection, MakeDetectionCost(*det, options_.jacobians),
                       MakeLoss(options_.detection_loss), {a, b}, {id});
    }
    return;
  }
  const Pair pair = b < a ? std::make_pair(b, a) : std::make_pair(a, b);
  rows_[id] = m;
  if (StackOf(pair)) {
    pending_[pair].push_back(id);  // rebuilt once, in FlushStacks, for all its new rows
    return;
  }
  graph_.AddFactor(FactorKind::kMeasurementStack, StackCost(pair.first.drone, {id}), nullptr,
                   {pair.first, pair.second}, {id});
}

std::optional<FactorId> FactorBuilder::StackOf(const Pair& pair) const {
  for (FactorId f : graph_.FactorsBetween(pair.first, pair.second)) {
    if (graph_.Factor(f).kind == FactorKind::kMeasurementStack) return f;
  }
  return std::nullopt;
}

void FactorBuilder::FlushStacks() {
  for (auto& [pair, added] : pending_) {
    const FactorId f = *StackOf(pair);
    std::vector<MeasurementId> rows = *graph_.Factor(f).measurements;
    rows.insert(rows.end(), added.begin(), added.end());
    graph_.ReplaceCost(f, StackCost(pair.first.drone, rows), rows);
  }
  pending_.clear();
}

std::unique_ptr<ceres::CostFunction> FactorBuilder::StackCost(
    DroneId first, const std::vector<MeasurementId>& ids) const {
  std::vector<RangeObservation> ranges;
  std::vector<DetectionObservation> detections;
  for (MeasurementId id : ids) {
    const Row& row = rows_.at(id);
    if (const auto* r = std::get_if<RangeObservation>(&row)) {
      ranges.push_back(*r);
    } else {
      detections.push_back(std::get<DetectionObservation>(row));
    }
  }
  if (options_.jacobians == JacobianMode::kAnalytic) {
    return std::make_unique<PairStackFactor>(first, ranges, detections, options_.uwb_loss,
                                             options_.detection_loss, options_.uwb_loss_long_only);
  }
  std::vector<StackedFactor::Part> parts;
  for (const auto& r : ranges) {
    parts.push_back({MakeUwbRangeCost(r, options_.jacobians), uwb_part_loss_, r.i != first,
                     options_.uwb_loss_long_only});
  }
  for (const auto& d : detections) {
    parts.push_back(
        {MakeDetectionCost(d, options_.jacobians), detection_part_loss_, d.observer != first});
  }
  return std::make_unique<StackedFactor>(std::move(parts));
}

Eigen::Vector3d FactorBuilder::DetectionZ(const DetectionObservation& m, const Pose4& observer,
                                          const Pose4& target) const {
  // m.z is the target at the detection's time; the factor's variable is the
  // target at its keyframe, target_delta (its own yaw frame) earlier.
  return m.z - YawRotation(target.yaw() - observer.yaw()) * m.target_delta;
}

double FactorBuilder::RangeError(const Keyframe& kf, const RangeObservation& m) const {
  return UwbPredictedRange(graph_.Value(kf.var.at(m.i)), graph_.Value(kf.var.at(m.j)), m.arm_i,
                           m.arm_j) -
         (m.range_m - m.bias_m);
}

Eigen::Vector3d FactorBuilder::DetectionError(const Keyframe& kf,
                                              const DetectionObservation& m) const {
  const Pose4 Po = graph_.Value(kf.var.at(m.observer));
  const Pose4 Pt = graph_.Value(kf.var.at(m.target));
  return PredictDetection(Po, Pt, m.sensor_offset) - DetectionZ(m, Po, Pt);
}

std::pair<double, int> FactorBuilder::RawErrors(DroneId d) const {
  double sum = 0;
  int n = 0;
  for (const auto& kf : window_) {
    for (const auto& m : kf.ranges) {
      if (!InGraph(m.id) || (m.i != d && m.j != d)) continue;
      const double e = RangeError(kf, m) / m.sigma_m;
      sum += e * e;
      ++n;
    }
    for (const auto& m : kf.detections) {
      if (!InGraph(m.id) || (m.observer != d && m.target != d)) continue;
      const Eigen::Vector3d e = DetectionError(kf, m);
      sum += e.dot(m.covariance.ldlt().solve(e)) / 3.0;
      ++n;
    }
  }
  return {sum, n};
}

std::optional<Pose4> FactorBuilder::PoseAt(DroneId d, Time t) const {
  const std::optional<Pose4> T = drones_.Alignment(d);
  const std::optional<VioSample> s = frames_.VioAt(d, t);
  if (!T || !s) return std::nullopt;
  return *T * ToPose4(*s);
}

std::vector<InnovationRow> FactorBuilder::InnovationRows(const std::deque<UwbRange>& ranges,
                                                         const std::deque<Detection>& detections,
                                                         DroneId d, Time after) const {
  std::vector<InnovationRow> rows;
  for (const auto& m : ranges) {
    if (!options_.use_uwb || m.t <= after || (m.from != d && m.to != d)) continue;
    const auto pf = PoseAt(m.from, m.t), pt = PoseAt(m.to, m.t);
    const auto sf = frames_.VioAt(m.from, m.t), st = frames_.VioAt(m.to, m.t);
    if (!pf || !pt || !sf || !st) continue;
    InnovationRow r;
    r.a = pf->TransformFrom(YawAlignedFromBody(sf->q) * Antenna(m.from, m.from_antenna));
    r.b = pt->TransformFrom(YawAlignedFromBody(st->q) * Antenna(m.to, m.to_antenna));
    if (m.from != d) std::swap(r.a, r.b);
    double scaled = 0;
    const double bias = RangeBias(m.from, m.to, m.range_m, &scaled);
    r.range = scaled - bias;
    r.sigma = std::isfinite(m.std_m) && m.std_m > 0 ? m.std_m : options_.uwb_sigma_m;
    rows.push_back(r);
  }
  for (const auto& m : detections) {
    if (!options_.use_detections || m.t <= after || (m.observer != d && m.target != d)) continue;
    const auto po = PoseAt(m.observer, m.t), pt = PoseAt(m.target, m.t);
    if (!po || !pt) continue;
    InnovationRow r;
    r.is_range = false;
    r.e = PredictDetection(*po, *pt) - m.p;
    // In the observer's yaw frame: a shift δ of the target moves the
    // detection by R(ψ_o)ᵀδ, of the observer by −R(ψ_o)ᵀδ.
    const Eigen::Matrix3d Rt = po->R().transpose();
    r.J = m.target == d ? Rt : Eigen::Matrix3d(-Rt);
    r.L = m.cov.llt().matrixL().solve(Eigen::Matrix3d::Identity());
    rows.push_back(r);
  }
  return rows;
}

void FactorBuilder::AddFactors(Keyframe& kf, bool gate) {
  for (const auto& [d, key] : kf.var) {
    if (Ready(d)) AddVioFactor(kf, d);
  }
  if (options_.use_uwb) AddRanges(kf, gate);
  if (options_.use_detections) AddDetections(kf, gate);
  if (options_.height.use) AddHeights(kf);
  FlushStacks();
}

void FactorBuilder::AddRanges(Keyframe& kf, bool gate) {
  for (const auto& m : kf.ranges) {
    if (InGraph(m.id) || kf.refused.count(m.id) || !Ready(m.i) || !Ready(m.j)) continue;
    const VariableKey ki = kf.var.at(m.i), kj = kf.var.at(m.j);
    if (graph_.IsConstant(ki) && graph_.IsConstant(kj)) continue;
    if (gate && options_.uwb_gate_m > 0 && std::abs(RangeError(kf, m)) > options_.uwb_gate_m) {
      kf.refused.insert(m.id);  // an outlier for good: never retried
      continue;
    }
    AddMeasurement(m, ki, kj);
  }
}

void FactorBuilder::AddDetections(Keyframe& kf, bool gate) {
  for (const auto& m : kf.detections) {
    if (InGraph(m.id) || !Ready(m.observer) || !Ready(m.target)) continue;
    const VariableKey ko = kf.var.at(m.observer), kt = kf.var.at(m.target);
    if (graph_.IsConstant(ko) && graph_.IsConstant(kt)) continue;
    if (gate && options_.detection_gate_chi2 > 0) {
      const Eigen::Vector3d e = DetectionError(kf, m);
      const double sp = options_.detection_gate_prediction_sigma_m;
      const Eigen::Matrix3d S = m.covariance + sp * sp * Eigen::Matrix3d::Identity();
      if (e.dot(S.ldlt().solve(e)) > options_.detection_gate_chi2) continue;
    }
    // The factor takes z at the target pose's time, with the relative yaw
    // estimated now.
    DetectionObservation at = m;
    at.z = DetectionZ(m, graph_.Value(ko), graph_.Value(kt));
    at.target_delta.setZero();
    AddMeasurement(at, ko, kt);
  }
}

}  // namespace swarmfuse
