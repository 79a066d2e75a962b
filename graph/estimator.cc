#include "graph/estimator.h"

#include <ceres/autodiff_cost_function.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "factors/uwb_range_factor.h"
#include "graph/alignment_cost.h"
#include "marginalization/fej_cost_function.h"

namespace swarmfuse {
namespace {

Pose4 ToPose4(const VioSample& s) { return Pose4FromPose6(s.p, s.q); }

// (x[2] − z)/σ on the alignment [x, y, z, yaw]: a known height difference of
// two VIO frames.
struct AlignmentHeightPrior {
  AlignmentHeightPrior(double z, double sigma) : z(z), sigma(sigma) {}
  template <typename T>
  bool operator()(const T* x, T* r) const {
    r[0] = (x[2] - T(z)) / T(sigma);
    return true;
  }
  double z, sigma;
};

// Largest distance between two of the poses' positions.
double PositionSpan(const std::vector<Pose4>& poses) {
  double span = 0;
  for (size_t i = 0; i < poses.size(); ++i) {
    for (size_t j = i + 1; j < poses.size(); ++j) {
      span = std::max(span, (poses[i].p() - poses[j].p()).norm());
    }
  }
  return span;
}

// Moves the measurements stamped at or before tf out of `pending`; those
// older than max_age are dropped, later ones wait for their frame.
template <typename M>
std::vector<M> TakeDue(std::vector<M>& pending, Time tf, double max_age) {
  std::vector<M> due, keep;
  for (auto& m : pending) {
    if (m.t > tf) {
      keep.push_back(std::move(m));
    } else if (m.t > tf - max_age) {
      due.push_back(std::move(m));
    }
  }
  pending.swap(keep);
  return due;
}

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

}  // namespace

std::vector<UwbRange> SwarmEstimator::Subsample(std::vector<UwbRange> all, Time tf, int n) const {
  std::vector<UwbRange> fresh;
  for (auto& r : all) {
    if (tf - r.t <= options_.keyframes.max_measurement_age_s) fresh.push_back(r);
  }
  return SubsampleBy(std::move(fresh), n, [](const UwbRange& r) {
    return std::make_pair(std::min(r.from, r.to), std::max(r.from, r.to));
  });
}

std::vector<Detection> SwarmEstimator::Subsample(std::vector<Detection> all, Time tf, int n) const {
  std::vector<Detection> fresh;
  for (auto& d : all) {
    if (tf - d.t <= options_.keyframes.max_measurement_age_s) fresh.push_back(d);
  }
  return SubsampleBy(std::move(fresh), n,
                     [](const Detection& d) { return std::make_pair(d.observer, d.target); });
}

void ApplyLogMeta(const LogMeta& meta, EstimatorOptions* options) {
  options->antennas = meta.antennas;
  options->range_calibration = meta.range_calibration;
  if (std::isfinite(meta.noise.uwb_std_m) && meta.noise.uwb_std_m > 0) {
    options->uwb_sigma_m = meta.noise.uwb_std_m;
  }
}

SwarmEstimator::SwarmEstimator(EstimatorOptions options)
    : options_(std::move(options)),
      uwb_part_loss_(MakeLoss(options_.uwb_loss)),
      detection_part_loss_(MakeLoss(options_.detection_loss)),
      rng_(options_.init.seed * 7919 + options_.self) {
  ValidateVioNoiseOptions(options_.vio_noise);
  if (options_.frame_rate_hz <= 0) throw std::invalid_argument("frame_rate_hz must be > 0");
  if (options_.keyframes.window_size < 2) throw std::invalid_argument("window_size must be ≥ 2");
  if (options_.keyframes.td1_m > options_.keyframes.td0_m) {
    throw std::invalid_argument("keyframes: td1_m must not exceed td0_m");
  }
}

SwarmEstimator::~SwarmEstimator() = default;

bool SwarmEstimator::IsInitialized(DroneId drone) const {
  if (drone == options_.self) return true;
  auto it = drones_.find(drone);
  return it != drones_.end() && it->second.initialized;
}

bool SwarmEstimator::Ready(DroneId drone) const { return IsInitialized(drone); }

std::optional<Pose4> SwarmEstimator::Alignment(DroneId drone) const {
  if (drone == options_.self) return Pose4();
  auto it = drones_.find(drone);
  if (it == drones_.end() || !it->second.initialized) return std::nullopt;
  return it->second.alignment;
}

KeyframeId SwarmEstimator::NewestKeyframeId() const {
  return window_.empty() ? -1 : window_.back().id;
}

std::vector<InitEvent> SwarmEstimator::TakeInitEvents() {
  std::vector<InitEvent> out;
  out.swap(init_events_);
  return out;
}

std::vector<SolveStats> SwarmEstimator::TakeSolveStats() {
  std::vector<SolveStats> out;
  out.swap(solve_stats_);
  return out;
}

void SwarmEstimator::OnMessage(const BroadcastMessage& msg) {
  if (const auto* v = std::get_if<VioSample>(&msg.payload)) {
    vio_[v->drone].Insert(*v);
  } else if (const auto* r = std::get_if<UwbRange>(&msg.payload)) {
    if (r->from != r->to && std::isfinite(r->range_m)) pending_ranges_.push_back(*r);
  } else if (const auto* d = std::get_if<Detection>(&msg.payload)) {
    if (d->observer != d->target) pending_detections_.push_back(*d);
  }
}

void SwarmEstimator::Advance(Time now, std::vector<RelativeEstimate>* solves) {
  const double dt = 1.0 / options_.frame_rate_hz;
  if (next_frame_t_ < 0) {
    auto it = vio_.find(options_.self);
    if (it == vio_.end() || it->second.empty()) return;
    next_frame_t_ = std::ceil(it->second.Latest()->t / dt) * dt;
  }
  while (next_frame_t_ <= now - options_.frame_delay_s + 1e-9) {
    ProcessFrame(next_frame_t_, solves);
    // Round to the tick grid so frame times never drift.
    next_frame_t_ = std::round(next_frame_t_ / dt + 1.0) * dt;
  }
}

Eigen::Vector3d SwarmEstimator::Antenna(DroneId d, int index) const {
  auto it = options_.antennas.find(d);
  if (it == options_.antennas.end() || index < 0 || index >= static_cast<int>(it->second.size())) {
    return Eigen::Vector3d::Zero();
  }
  return it->second[index];
}

double SwarmEstimator::RangeBias(DroneId a, DroneId b, double raw, double* scaled) const {
  auto it = options_.range_calibration.find({a, b});
  if (it == options_.range_calibration.end()) it = options_.range_calibration.find({b, a});
  if (it == options_.range_calibration.end()) {
    *scaled = raw;
    return 0.0;
  }
  *scaled = it->second.scale * raw;
  return it->second.bias_m;
}

void SwarmEstimator::ProcessFrame(Time tf, std::vector<RelativeEstimate>* solves) {
  const auto self_it = vio_.find(options_.self);
  if (self_it == vio_.end()) return;
  const auto self_vio =
      self_it->second.At(tf, options_.max_vio_gap_s, options_.max_vio_extrapolation_s);
  // Measurements stamped within this age of the frame join it.
  const double max_age = 1.5 / options_.frame_rate_hz + 0.05;

  std::vector<UwbRange> ranges = TakeDue(pending_ranges_, tf, max_age);
  std::vector<Detection> dets = TakeDue(pending_detections_, tf, max_age);
  if (!self_vio) return;

  std::map<DroneId, VioSample> vio;
  vio[options_.self] = *self_vio;
  for (auto& [d, buf] : vio_) {
    if (d == options_.self) continue;
    auto s = buf.At(tf, options_.max_vio_gap_s, options_.max_vio_extrapolation_s);
    if (s) vio[d] = *s;
    buf.PruneBefore(tf - 2.0);
  }
  self_it->second.PruneBefore(tf - 2.0);

  if (!options_.use_detections) dets.clear();
  dets = ResolveAnonymous(dets, vio);

  // Measurements between keyframes are kept and, when the next keyframe
  // comes, moved onto it with each drone's VIO motion (see AddKeyframe).
  const auto& ko = options_.keyframes;
  if (ko.use_intermediate_measurements) {
    interval_ranges_.insert(interval_ranges_.end(), ranges.begin(), ranges.end());
    interval_detections_.insert(interval_detections_.end(), dets.begin(), dets.end());
  }
  if (!IsKeyframe(tf, vio, dets)) return;
  if (ko.use_intermediate_measurements) {
    ranges = Subsample(std::move(interval_ranges_), tf, ko.max_ranges_per_pair);
    dets = Subsample(std::move(interval_detections_), tf, ko.max_detections_per_pair);
    interval_ranges_.clear();
    interval_detections_.clear();
  }
  AddKeyframe(tf, std::move(vio), std::move(ranges), std::move(dets));

  for (DroneId d : seen_) {
    if (!IsInitialized(d)) TryInitialize(d, tf);
  }
  while (static_cast<int>(window_.size()) > options_.keyframes.window_size) Marginalize();

  bool any = false;
  for (const auto& [d, st] : drones_) any |= st.initialized;
  if (!any) return;
  const SolveReport report = SolveNow();
  solve_stats_.back().t = tf;
  (void)report;
  CheckHealth();
  RefreshAlignments();
  EmitSolve(window_.back(), solves);
}

bool SwarmEstimator::IsKeyframe(Time tf, const std::map<DroneId, VioSample>& vio,
                                const std::vector<Detection>& dets) const {
  if (window_.empty()) return true;
  const Keyframe& last = window_.back();
  for (const auto& [d, s] : vio) {
    bool in_window = false;
    for (const auto& kf : window_) in_window |= kf.var.count(d) > 0;
    if (!in_window) return true;
  }
  // The paper's rules look at drone k only; with any_drone_motion they apply
  // to every drone, so the window also advances while k hovers.
  for (const auto& [d, s] : vio) {
    if (d != options_.self && !options_.keyframes.any_drone_motion) continue;
    auto it = last.vio.find(d);
    if (it == last.vio.end()) continue;
    const double moved = (s.p - it->second.p).norm();
    if (moved > options_.keyframes.td0_m) return true;
    if (moved > options_.keyframes.td1_m) {
      for (const auto& det : dets) {
        if (det.observer == d || det.target == d) return true;
      }
    }
  }
  return options_.keyframes.max_interval_s > 0 &&
         tf - last.t >= options_.keyframes.max_interval_s - 1e-9;
}

Pose4 SwarmEstimator::CurrentPose(const Keyframe& kf, DroneId drone) const {
  return graph_.Value(kf.var.at(drone));
}

std::vector<Detection> SwarmEstimator::ResolveAnonymous(
    const std::vector<Detection>& dets, const std::map<DroneId, VioSample>& vio) const {
  std::vector<Detection> out;
  std::map<DroneId, std::vector<Detection>> anon;
  for (const auto& d : dets) {
    if (d.target == kAnonymousDrone) {
      anon[d.observer].push_back(d);
    } else {
      out.push_back(d);
    }
  }
  auto predicted = [&](DroneId d) -> std::optional<Pose4> {
    auto it = vio.find(d);
    if (it == vio.end() || !IsInitialized(d)) return std::nullopt;
    return *Alignment(d) * ToPose4(it->second);
  };
  for (auto& [obs, list] : anon) {
    const auto p_obs = predicted(obs);
    if (!p_obs) continue;  // before initialization anonymous detections are ignored
    // Disparity of every (detection, candidate) pair; match greedily by the
    // least disparity, one-to-one, under the gate. Unmatched are outliers.
    struct Pair {
      double disparity;
      size_t det;
      DroneId target;
    };
    std::vector<Pair> pairs;
    for (size_t i = 0; i < list.size(); ++i) {
      for (const auto& [cand, s] : vio) {
        if (cand == obs) continue;
        const auto p = predicted(cand);
        if (!p) continue;
        const double disp = (p_obs->TransformTo(p->p()) - list[i].p).norm();
        if (disp <= options_.anonymous_match_gate_m) pairs.push_back({disp, i, cand});
      }
    }
    std::sort(pairs.begin(), pairs.end(),
              [](const Pair& a, const Pair& b) { return a.disparity < b.disparity; });
    std::set<size_t> used_det;
    std::set<DroneId> used_target;
    for (const auto& p : pairs) {
      if (used_det.count(p.det) || used_target.count(p.target)) continue;
      used_det.insert(p.det);
      used_target.insert(p.target);
      Detection d = list[p.det];
      d.target = p.target;
      out.push_back(d);
    }
  }
  return out;
}

void SwarmEstimator::AddKeyframe(Time tf, std::map<DroneId, VioSample> vio,
                                 std::vector<UwbRange> ranges, std::vector<Detection> dets) {
  Keyframe kf;
  kf.id = next_keyframe_id_++;
  kf.t = tf;
  kf.vio = std::move(vio);
  const auto& pr = options_.pruning;
  std::optional<Eigen::Vector3d> self_p;
  if (auto it = kf.vio.find(options_.self); it != kf.vio.end()) self_p = it->second.p;
  // Drone d, at VIO sample s, still is its variable v: it hovers (VIO motion
  // since v's keyframe below the thresholds), v spans at most max_span_s, and
  // k itself has moved at most max_self_motion_m since.
  auto hovers = [&](DroneId d, const PoseVar& v, const VioSample& s) {
    const Pose4 delta = Between(ToPose4(v.vio), ToPose4(s));
    if (delta.p().norm() >= pr.max_displacement_m) return false;
    if (std::abs(delta.yaw()) >= pr.max_yaw_change_rad) return false;
    if (pr.max_span_s > 0 && s.t - v.vio.t > pr.max_span_s + 1e-9) return false;
    if (d == options_.self || pr.max_self_motion_m <= 0) return true;
    return self_p && v.self_p && (*self_p - *v.self_p).norm() <= pr.max_self_motion_m;
  };
  for (const auto& [d, s] : kf.vio) {
    seen_.insert(d);
    std::optional<VariableKey> prev;
    for (auto it = window_.rbegin(); it != window_.rend(); ++it) {
      auto v = it->var.find(d);
      if (v != it->var.end()) {
        prev = v->second;
        break;
      }
    }
    const bool hover = pr.enabled && prev && hovers(d, vars_.at(*prev), s);
    kf.hover[d] = hover;
    if (d != options_.self) {
      ++kf.unpruned_variables;
      if (prev) ++kf.unpruned_residuals;  // its VIO motion factor
    }
    if (hover) {
      kf.var[d] = *prev;
      ++vars_.at(*prev).refs;
      continue;
    }
    const VariableKey key{d, kf.id};
    vars_[key] = PoseVar{key, s, 1, self_p};
    kf.var[d] = key;
    if (d == options_.self) {
      graph_.AddVariable(key, ToPose4(s), /*constant=*/true);
    } else if (IsInitialized(d)) {
      graph_.AddVariable(key, drones_.at(d).alignment * ToPose4(s));
    }
  }

  // The measurement at its own stamp t is moved onto the variable's pose with
  // the drone's VIO motion from the variable's keyframe to t.
  auto motion_to = [&](DroneId d, Time t) -> std::pair<Pose4, Eigen::Matrix3d> {
    const VioSample& anchor = vars_.at(kf.var.at(d)).vio;
    auto s = vio_[d].At(t, options_.max_vio_gap_s, options_.max_vio_extrapolation_s);
    const VioSample& at = s ? *s : kf.vio.at(d);
    return {Between(ToPose4(anchor), ToPose4(at)), YawAlignedFromBody(at.q)};
  };

  // Blocks these measurements would make without pruning: one per
  // measurement, or with stacking one per drone pair.
  std::set<std::pair<DroneId, DroneId>> unpruned_pairs;
  auto CountUnpruned = [&](DroneId a, DroneId b) {
    if (options_.stack_measurements) {
      unpruned_pairs.insert({std::min(a, b), std::max(a, b)});
    } else {
      ++kf.unpruned_residuals;
    }
  };
  for (const auto& r : ranges) {
    if (!kf.vio.count(r.from) || !kf.vio.count(r.to)) continue;
    RangeMeas m;
    m.a = r.from;
    m.b = r.to;
    m.bias_m = RangeBias(r.from, r.to, r.range_m, &m.range_m);
    m.sigma_m = std::isfinite(r.std_m) && r.std_m > 0 ? r.std_m : options_.uwb_sigma_m;
    const auto [da, Ra] = motion_to(r.from, r.t);
    const auto [db, Rb] = motion_to(r.to, r.t);
    m.arm_a = da.TransformFrom(Ra * Antenna(r.from, r.from_antenna));
    m.arm_b = db.TransformFrom(Rb * Antenna(r.to, r.to_antenna));
    CountUnpruned(r.from, r.to);
    if (kf.hover.at(r.from) && kf.hover.at(r.to)) {
      // Both drones hover: the range adds (almost) nothing new.
      if (pr.range_policy == HoverPruningOptions::RangePolicy::kMerge) {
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

  for (const auto& d : dets) {
    if (!kf.vio.count(d.observer) || !kf.vio.count(d.target)) continue;
    DetMeas m;
    m.observer = d.observer;
    m.target = d.target;
    const Pose4 dobs = motion_to(d.observer, d.t).first;
    m.target_delta = motion_to(d.target, d.t).first.p();
    // Observer at t, in its variable's yaw frame: z' = δp + R(δψ)·z.
    const Eigen::Matrix3d R = dobs.R();
    m.z = dobs.p() + R * d.p;
    m.cov = R * d.cov * R.transpose();
    m.offset.setZero();
    CountUnpruned(d.observer, d.target);
    kf.detections.push_back(m);
  }
  kf.unpruned_residuals += static_cast<int>(unpruned_pairs.size());

  window_.push_back(std::move(kf));
  AddFactors(window_.back(), /*gate=*/true);
}

void SwarmEstimator::MergeRange(const Keyframe& kf, const RangeMeas& m) {
  // Fold into the newest range between the same two variables: the weighted
  // mean of the corrected ranges carries the information of both.
  for (auto it = window_.rbegin(); it != window_.rend(); ++it) {
    for (auto& o : it->ranges) {
      const bool same = (o.a == m.a && o.b == m.b) || (o.a == m.b && o.b == m.a);
      if (!same || o.pruned || it->var.at(o.a) != kf.var.at(o.a) ||
          it->var.at(o.b) != kf.var.at(o.b)) {
        continue;
      }
      const double wa = 1.0 / (o.sigma_m * o.sigma_m), wb = 1.0 / (m.sigma_m * m.sigma_m);
      const double mean = (wa * (o.range_m - o.bias_m) + wb * (m.range_m - m.bias_m)) / (wa + wb);
      o.range_m = mean + o.bias_m;
      o.sigma_m = 1.0 / std::sqrt(wa + wb);
      if (o.factor) {
        graph_.RemoveFactor(*o.factor);
        o.factor.reset();
        AddFactors(*it, /*gate=*/false);
      }
      return;
    }
  }
}

void SwarmEstimator::AddVioFactor(Keyframe& kf, DroneId d) {
  if (d == options_.self || kf.vio_factor.count(d) || kf.hover.at(d)) return;
  // The previous keyframe of d in the window.
  const Keyframe* prev = nullptr;
  for (const auto& k : window_) {
    if (k.id >= kf.id) break;
    if (k.var.count(d)) prev = &k;
  }
  if (!prev) return;
  const VariableKey a = prev->var.at(d), b = kf.var.at(d);
  if (a == b || !graph_.HasVariable(a) || !graph_.HasVariable(b)) return;
  const Pose4 delta = Between(ToPose4(vars_.at(a).vio), ToPose4(vars_.at(b).vio));
  const Matrix4 L = VioMotionSqrtInformation(delta.p().norm(), options_.vio_noise);
  kf.vio_factor[d] = AddGraphFactor(
      FactorKind::kVioMotion, MakeVioMotionCost(VioMotionMeasurement(delta, L), options_.jacobians),
      nullptr, {a, b});
}

FactorId SwarmEstimator::AddGraphFactor(FactorKind kind, std::unique_ptr<ceres::CostFunction> cost,
                                        std::unique_ptr<ceres::LossFunction> loss,
                                        std::vector<VariableKey> keys) {
  if (Fej() && first_estimates_.AnyOf(keys)) {
    cost = std::make_unique<marginalization::FejCostFunction>(std::move(cost),
                                                              first_estimates_.PointsFor(keys));
  }
  return graph_.AddFactor(kind, std::move(cost), std::move(loss), std::move(keys));
}

FactorId SwarmEstimator::AddMeasurement(const Measurement& m, const VariableKey& a,
                                        const VariableKey& b) {
  const auto* range = std::get_if<UwbRangeMeasurement>(&m);
  const auto* det = std::get_if<DetectionMeasurement>(&m);
  if (!options_.stack_measurements) {
    if (range) {
      return AddGraphFactor(FactorKind::kUwb, MakeUwbRangeCost(*range, options_.jacobians),
                            MakeLoss(options_.uwb_loss), {a, b});
    }
    return AddGraphFactor(FactorKind::kDetection, MakeDetectionCost(*det, options_.jacobians),
                          MakeLoss(options_.detection_loss), {a, b});
  }
  const bool reversed = b < a;
  const auto key = reversed ? std::make_pair(b, a) : std::make_pair(a, b);
  const std::vector<VariableKey> keys = {key.first, key.second};
  auto it = stacks_.find(key);
  if (it != stacks_.end() && !graph_.HasFactor(it->second.factor)) {
    stacks_.erase(it);
    it = stacks_.end();
  }
  const bool fresh = it == stacks_.end();
  if (fresh) it = stacks_.emplace(key, Stack{}).first;
  Stack& st = it->second;
  if (range) {
    st.ranges.push_back({*range, reversed});
  } else {
    st.detections.push_back({*det, reversed});
  }
  if (fresh) {
    st.factor = graph_.AddFactor(FactorKind::kMeasurementStack, StackCost(st, keys), nullptr, keys);
  } else {
    st.stale = true;  // rebuilt once, in FlushStacks, for all its new rows
  }
  return st.factor;
}

void SwarmEstimator::FlushStacks() {
  for (auto& [key, st] : stacks_) {
    if (!st.stale) continue;
    graph_.ReplaceCost(st.factor, StackCost(st, {key.first, key.second}));
    st.stale = false;
  }
}

std::unique_ptr<ceres::CostFunction> SwarmEstimator::StackCost(
    const Stack& st, const std::vector<VariableKey>& keys) const {
  std::unique_ptr<ceres::CostFunction> cost;
  if (options_.jacobians == JacobianMode::kAnalytic) {
    cost = std::make_unique<PairStackFactor>(st.ranges, st.detections, uwb_part_loss_,
                                             detection_part_loss_);
  } else {
    std::vector<StackedFactor::Part> parts;
    for (const auto& r : st.ranges) {
      parts.push_back(
          {MakeUwbRangeCost(r.measurement, options_.jacobians), uwb_part_loss_, r.reversed});
    }
    for (const auto& d : st.detections) {
      parts.push_back(
          {MakeDetectionCost(d.measurement, options_.jacobians), detection_part_loss_, d.reversed});
    }
    cost = std::make_unique<StackedFactor>(std::move(parts));
  }
  if (Fej() && first_estimates_.AnyOf(keys)) {
    cost = std::make_unique<marginalization::FejCostFunction>(std::move(cost),
                                                              first_estimates_.PointsFor(keys));
  }
  return cost;
}

void SwarmEstimator::PruneStacks() {
  for (auto it = stacks_.begin(); it != stacks_.end();) {
    it = graph_.HasFactor(it->second.factor) ? std::next(it) : stacks_.erase(it);
  }
}

Eigen::Vector3d SwarmEstimator::DetectionZ(const DetMeas& m, const Pose4& observer,
                                           const Pose4& target) const {
  // m.z is the target at the detection's time; the factor's variable is the
  // target at its keyframe, target_delta (its own yaw frame) earlier.
  return m.z - YawRotation(target.yaw() - observer.yaw()) * m.target_delta;
}

double SwarmEstimator::RangeError(const Keyframe& kf, const RangeMeas& m) const {
  return UwbPredictedRange(graph_.Value(kf.var.at(m.a)), graph_.Value(kf.var.at(m.b)), m.arm_a,
                           m.arm_b) -
         (m.range_m - m.bias_m);
}

Eigen::Vector3d SwarmEstimator::DetectionError(const Keyframe& kf, const DetMeas& m) const {
  const Pose4 Po = graph_.Value(kf.var.at(m.observer));
  const Pose4 Pt = graph_.Value(kf.var.at(m.target));
  return PredictDetection(Po, Pt, m.offset) - DetectionZ(m, Po, Pt);
}

std::pair<double, int> SwarmEstimator::RawErrors(DroneId d) const {
  double sum = 0;
  int n = 0;
  for (const auto& kf : window_) {
    for (const auto& m : kf.ranges) {
      if (!m.factor || (m.a != d && m.b != d)) continue;
      const double e = RangeError(kf, m) / m.sigma_m;
      sum += e * e;
      ++n;
    }
    for (const auto& m : kf.detections) {
      if (!m.factor || (m.observer != d && m.target != d)) continue;
      const Eigen::Vector3d e = DetectionError(kf, m);
      sum += e.dot(m.cov.ldlt().solve(e)) / 3.0;
      ++n;
    }
  }
  return {sum, n};
}

void SwarmEstimator::AddFactors(Keyframe& kf, bool gate) {
  for (const auto& [d, key] : kf.var) {
    if (Ready(d)) AddVioFactor(kf, d);
  }
  if (options_.use_uwb) {
    for (auto& m : kf.ranges) {
      if (m.factor || m.pruned || !Ready(m.a) || !Ready(m.b)) continue;
      const VariableKey ka = kf.var.at(m.a), kb = kf.var.at(m.b);
      if (graph_.IsConstant(ka) && graph_.IsConstant(kb)) continue;
      UwbRangeMeasurement um;
      um.range_m = m.range_m;
      um.sigma_m = m.sigma_m;
      um.bias_m = m.bias_m;
      um.antenna_i = m.arm_a;
      um.antenna_j = m.arm_b;
      if (gate && options_.uwb_gate_m > 0) {
        if (std::abs(RangeError(kf, m)) > options_.uwb_gate_m) {
          m.pruned = true;  // an outlier for good: never retried
          continue;
        }
      }
      m.factor = AddMeasurement(um, ka, kb);
    }
  }
  if (options_.use_detections) {
    for (auto& m : kf.detections) {
      if (m.factor || !Ready(m.observer) || !Ready(m.target)) continue;
      const VariableKey ko = kf.var.at(m.observer), kt = kf.var.at(m.target);
      if (graph_.IsConstant(ko) && graph_.IsConstant(kt)) continue;
      const DetectionMeasurement dm(DetectionZ(m, graph_.Value(ko), graph_.Value(kt)), m.cov,
                                    m.offset);
      if (gate && options_.detection_gate_chi2 > 0) {
        const Eigen::Vector3d e = DetectionError(kf, m);
        const double sp = options_.detection_gate_prediction_sigma_m;
        const Eigen::Matrix3d S = m.cov + sp * sp * Eigen::Matrix3d::Identity();
        if (e.dot(S.ldlt().solve(e)) > options_.detection_gate_chi2) continue;
      }
      m.factor = AddMeasurement(dm, ko, kt);
    }
  }
  FlushStacks();
}

void SwarmEstimator::TryInitialize(DroneId drone, Time t) {
  DroneState& state = drones_[drone];
  if (t - state.last_attempt < options_.init.retry_interval_s) return;
  // Constraints between `drone` and drones already placed in k's frame.
  std::vector<std::unique_ptr<AlignmentCost>> costs;
  int n_ranges = 0, n_dets = 0;
  double motion_self = 0, motion_drone = 0;
  const Keyframe* prev = nullptr;
  std::optional<Eigen::Vector3d> det_anchor_world;  // a detection's position of `drone`
  std::optional<Pose4> det_anchor_vio;
  for (const auto& kf : window_) {
    if (!kf.var.count(drone)) continue;
    if (prev) {
      motion_drone += (kf.vio.at(drone).p - prev->vio.at(drone).p).norm();
      motion_self += (kf.vio.at(options_.self).p - prev->vio.at(options_.self).p).norm();
    }
    prev = &kf;
    const Pose4 V = ToPose4(vars_.at(kf.var.at(drone)).vio);
    if (options_.use_uwb || options_.init_uses_uwb) {
      for (const auto& m : kf.ranges) {
        if (m.a != drone && m.b != drone) continue;
        const DroneId other = m.a == drone ? m.b : m.a;
        if (!Ready(other) || !graph_.HasVariable(kf.var.at(other))) continue;
        UwbRangeMeasurement um;
        um.range_m = m.range_m;
        um.sigma_m = m.sigma_m;
        um.bias_m = m.bias_m;
        um.antenna_i = m.arm_a;
        um.antenna_j = m.arm_b;
        costs.push_back(std::make_unique<AlignmentCost>(
            std::make_unique<UwbRangeFactor>(um), m.a == drone ? 0 : 1, V, CurrentPose(kf, other)));
        ++n_ranges;
      }
    }
    if (options_.use_detections) {
      for (const auto& m : kf.detections) {
        if (m.observer != drone && m.target != drone) continue;
        const DroneId other = m.observer == drone ? m.target : m.observer;
        if (!Ready(other) || !graph_.HasVariable(kf.var.at(other))) continue;
        // m.z is the target at the detection's own time: move the target's
        // pose there with its VIO motion since its keyframe (target_delta),
        // rather than at its keyframe (as AddFactors does, with the yaw).
        auto at_detection = [&](const Pose4& P) {
          return Pose4(P.p() + P.R() * m.target_delta, P.yaw());
        };
        const Pose4 P_other = CurrentPose(kf, other);
        const bool is_target = m.target == drone;
        const Pose4 V_det = is_target ? at_detection(V) : V;
        const Pose4 P_other_det = is_target ? P_other : at_detection(P_other);
        costs.push_back(
            std::make_unique<AlignmentCost>(std::make_unique<DetectionFactor>(m.z, m.cov, m.offset),
                                            is_target ? 1 : 0, V_det, P_other_det));
        ++n_dets;
        if (is_target && !det_anchor_world) {
          det_anchor_world = P_other.TransformFrom(m.z);
          det_anchor_vio = V_det;
        }
      }
    }
  }
  const auto& io = options_.init;
  const bool enough_ranges =
      n_ranges >= io.min_ranges && motion_self + motion_drone >= io.min_motion_m;
  const bool enough_dets =
      n_dets >= io.min_detections && (n_dets + n_ranges) >= io.min_detections + 2;
  if (!enough_ranges && !enough_dets) return;
  state.last_attempt = t;

  // Trials: yaw hypotheses × translation starts; keep the lowest cost.
  struct Trial {
    Pose4 T;
    double cost;
  };
  std::vector<Trial> trials;
  const int n_yaw = io.small_yaw_assumption ? 1 : std::max(1, io.yaw_hypotheses);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Keyframe& ref = *prev;
  const Pose4 P_self_ref = ToPose4(ref.vio.at(options_.self));
  const Pose4 V_ref = ToPose4(vars_.at(ref.var.at(drone)).vio);
  double ref_range = 2.0;
  for (const auto& m : ref.ranges) {
    if ((m.a == drone && m.b == options_.self) || (m.b == drone && m.a == options_.self)) {
      ref_range = m.range_m - m.bias_m;
    }
  }
  std::optional<double> known_z;  // T.z from the height reference
  {
    const auto& ho = io.height_offsets;
    auto oi = ho.find(drone), ok = ho.find(options_.self);
    if (oi != ho.end() && ok != ho.end()) known_z = oi->second - ok->second;
  }
  std::unique_ptr<ceres::CostFunction> height_prior;
  if (known_z) {
    if (!(io.height_sigma_m > 0)) throw std::invalid_argument("init.height_sigma_m must be > 0");
    height_prior = std::make_unique<ceres::AutoDiffCostFunction<AlignmentHeightPrior, 1, 4>>(
        new AlignmentHeightPrior(*known_z, io.height_sigma_m));
  }
  for (int h = 0; h < n_yaw; ++h) {
    const double yaw0 = io.small_yaw_assumption ? 0.0 : -M_PI + (h + 0.5) * 2.0 * M_PI / n_yaw;
    const int n_trans = det_anchor_world ? 1 : std::max(1, io.translation_trials);
    for (int k = 0; k < n_trans; ++k) {
      Eigen::Vector3d p_start;
      Pose4 V0 = V_ref;
      if (det_anchor_world) {
        p_start = *det_anchor_world;
        V0 = *det_anchor_vio;
      } else {
        Eigen::Vector3d u(unit(rng_), unit(rng_), 0.3 * unit(rng_));
        p_start = P_self_ref.p() + ref_range * u.normalized();
      }
      double x[4];
      // yaw0 is the drone's heading in k's frame, so T.yaw = yaw0 − ψ(V0);
      // the small-yaw assumption is about the frames instead: T.yaw = 0.
      // Then T.p = p_start − R(T.yaw)·p(V0) puts T·V0 at p_start.
      const double T_yaw = io.small_yaw_assumption ? 0.0 : yaw0 - V0.yaw();
      const Eigen::Vector3d tp = p_start - YawRotation(T_yaw) * V0.p();
      x[0] = tp.x();
      x[1] = tp.y();
      x[2] = known_z ? *known_z : tp.z();
      x[3] = T_yaw;
      ceres::Problem::Options po;
      po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
      ceres::Problem problem(po);
      for (auto& c : costs) problem.AddResidualBlock(c.get(), new ceres::CauchyLoss(1.0), x);
      if (height_prior) problem.AddResidualBlock(height_prior.get(), nullptr, x);
      ceres::Solver::Options so;
      so.linear_solver_type = ceres::DENSE_QR;
      so.max_num_iterations = 40;
      so.logging_type = ceres::SILENT;
      ceres::Solver::Summary summary;
      ceres::Solve(so, &problem, &summary);
      trials.push_back({Pose4(x[0], x[1], x[2], x[3]), summary.final_cost});
    }
  }
  std::sort(trials.begin(), trials.end(),
            [](const Trial& a, const Trial& b) { return a.cost < b.cost; });
  int residuals = 0;
  for (const auto& c : costs) residuals += c->num_residuals();
  if (height_prior) ++residuals;
  const Trial& best = trials.front();
  const double normalized = 2.0 * best.cost / std::max(1, residuals);
  if (normalized > io.max_normalized_cost) return;
  // Compare where two alignments put the drone over its keyframes, not the
  // raw T (T.yaw and T.p trade off), and its yaw only if the drone moved.
  std::vector<Pose4> V_window;
  for (const auto& kf : window_) {
    auto v = kf.var.find(drone);
    if (v != kf.var.end()) V_window.push_back(ToPose4(vars_.at(v->second).vio));
  }
  const bool yaw_counts = PositionSpan(V_window) >= io.yaw_free_below_m;
  for (size_t i = 1; i < trials.size(); ++i) {
    double pd = 0;
    for (const Pose4& V : V_window) {
      pd = std::max(pd, ((trials[i].T * V).p() - (best.T * V).p()).norm());
    }
    const double yaw_d = std::abs(WrapAngle(trials[i].T.yaw() - best.T.yaw()));
    if (pd > io.distinct_position_m || (yaw_counts && yaw_d > io.distinct_yaw_rad)) {
      if (trials[i].cost < io.ambiguity_ratio * best.cost) return;  // ambiguous: wait
      break;
    }
  }
  const bool reinit = drones_[drone].bad_solves < 0;
  InstallDrone(drone, best.T);
  init_events_.push_back(InitEvent{t, options_.self, drone, reinit, normalized});
}

void SwarmEstimator::InstallDrone(DroneId drone, const Pose4& alignment) {
  DroneState& st = drones_[drone];
  st.initialized = true;
  st.alignment = alignment;
  st.bad_solves = 0;
  for (const auto& [key, pv] : vars_) {
    if (key.drone == drone && !graph_.HasVariable(key)) {
      graph_.AddVariable(key, alignment * ToPose4(pv.vio));
    }
  }
  // Gated against the new alignment: an outlier of the window (e.g. a false
  // positive detection) must not enter unchecked, where CheckHealth's mean
  // of raw squared residuals would see it and uninstall the drone again.
  for (auto& kf : window_) AddFactors(kf, /*gate=*/true);
}

void SwarmEstimator::UninstallDrone(DroneId drone) {
  drones_[drone].initialized = false;
  drones_[drone].bad_solves = -1;  // marks the next initialization as a re-init
  for (const auto& [key, pv] : vars_) {
    if (key.drone == drone && graph_.HasVariable(key)) {
      graph_.RemoveVariable(key);
      first_estimates_.Forget(key);
    }
  }
  for (auto& kf : window_) {
    for (auto it = kf.vio_factor.begin(); it != kf.vio_factor.end();) {
      it = (it->second && !graph_.HasFactor(*it->second)) ? kf.vio_factor.erase(it) : ++it;
    }
    for (auto& m : kf.ranges) {
      if (m.factor && !graph_.HasFactor(*m.factor)) m.factor.reset();
      // Refused against the old estimate: gate it again against the next.
      if (m.a == drone || m.b == drone) m.pruned = false;
    }
    for (auto& m : kf.detections) {
      if (m.factor && !graph_.HasFactor(*m.factor)) m.factor.reset();
    }
  }
  if (prior_factor_ && !graph_.HasFactor(*prior_factor_)) prior_factor_.reset();
  PruneStacks();
}

void SwarmEstimator::CheckHealth() {
  // A drone whose measurements the gates mostly refuse has drifted away from
  // them: gating against its estimate only keeps the corrections out, so
  // they are let in again, ungated (the robust losses still apply).
  const auto& io = options_.init;
  std::vector<DroneId> lost;
  for (const auto& [d, st] : drones_) {
    if (!st.initialized || io.lost_gated_fraction <= 0) continue;
    int used = 0, gated = 0;
    for (const auto& kf : window_) {
      if (options_.use_uwb) {
        for (const auto& m : kf.ranges) {
          if (m.a != d && m.b != d) continue;
          if (!Ready(m.a) || !Ready(m.b)) continue;
          used += m.factor.has_value();
          gated += m.pruned;
        }
      }
      if (options_.use_detections) {
        for (const auto& m : kf.detections) {
          if (m.observer != d && m.target != d) continue;
          if (!Ready(m.observer) || !Ready(m.target)) continue;
          used += m.factor.has_value();
          gated += !m.factor.has_value();  // refused by the detection gate
        }
      }
    }
    if (gated >= io.lost_min_gated && gated >= io.lost_gated_fraction * (used + gated)) {
      lost.push_back(d);
    }
  }
  for (DroneId d : lost) {
    for (auto& kf : window_) {
      for (auto& m : kf.ranges) {
        if (m.a == d || m.b == d) m.pruned = false;
      }
      AddFactors(kf, /*gate=*/false);
    }
  }
  for (auto& [d, st] : drones_) {
    if (!st.initialized) continue;
    // Raw errors, not robustified: a wrong alignment shows in all of them.
    const auto [sum, n] = RawErrors(d);
    if (n >= 5 && sum / n > options_.init.reinit_normalized_cost) {
      if (++st.bad_solves >= options_.init.reinit_solves) UninstallDrone(d);
    } else {
      st.bad_solves = 0;
    }
  }
}

void SwarmEstimator::RefreshAlignments() {
  for (auto& [d, st] : drones_) {
    if (!st.initialized) continue;
    for (auto it = window_.rbegin(); it != window_.rend(); ++it) {
      auto v = it->var.find(d);
      if (v == it->var.end() || !graph_.HasVariable(v->second)) continue;
      st.alignment = graph_.Value(v->second) * ToPose4(vars_.at(v->second).vio).Inverse();
      break;
    }
  }
}

void SwarmEstimator::EmitSolve(const Keyframe& kf, std::vector<RelativeEstimate>* out) const {
  if (!out) return;
  const Pose4 P_self = ToPose4(kf.vio.at(options_.self));
  for (const auto& [d, s] : kf.vio) {
    if (d == options_.self || !IsInitialized(d)) continue;
    RelativeEstimate e;
    e.t = kf.t;
    e.observer = options_.self;
    e.target = d;
    e.pose = Between(P_self, drones_.at(d).alignment * ToPose4(s));
    e.kind = RelativeEstimate::Kind::kSolve;
    out->push_back(e);
  }
}

void SwarmEstimator::Predict(Time now, std::vector<RelativeEstimate>* out) const {
  const auto self_it = vio_.find(options_.self);
  if (self_it == vio_.end()) return;
  const double ext = options_.max_prediction_extrapolation_s;
  const auto s_self = self_it->second.At(now, options_.max_vio_gap_s, ext);
  if (!s_self) return;
  const Pose4 P_self = ToPose4(*s_self);
  for (const auto& [d, st] : drones_) {
    if (!st.initialized) continue;
    auto it = vio_.find(d);
    if (it == vio_.end()) continue;
    const auto s = it->second.At(now, options_.max_vio_gap_s, ext);
    if (!s) continue;
    RelativeEstimate e;
    e.t = now;
    e.observer = options_.self;
    e.target = d;
    e.pose = Between(P_self, st.alignment * ToPose4(*s));
    e.kind = RelativeEstimate::Kind::kPrediction;
    out->push_back(e);
  }
}

SolveReport SwarmEstimator::SolveNow() {
  const SolveReport r = graph_.Solve(options_.solver);
  SolveStats s;
  s.t = window_.empty() ? 0.0 : window_.back().t;
  s.observer = options_.self;
  s.solve_ms = r.total_ms;
  s.iterations = r.iterations;
  s.residuals = r.residual_blocks;
  s.variables = r.variables;
  s.keyframes = static_cast<int>(window_.size());
  // What the same window would hold without pruning, for the same drones.
  int unpruned_res = 0, unpruned_vars = 0;
  for (const auto& kf : window_) {
    unpruned_res += kf.unpruned_residuals;
    unpruned_vars += kf.unpruned_variables;
  }
  s.residuals_before_pruning = options_.pruning.enabled ? unpruned_res : s.residuals;
  s.variables_before_pruning = options_.pruning.enabled ? unpruned_vars : s.variables;
  solve_stats_.push_back(s);
  return r;
}

void SwarmEstimator::Marginalize() {
  Keyframe& oldest = window_.front();
  std::vector<VariableKey> removed_free, removed_const;
  for (const auto& [d, key] : oldest.var) {
    PoseVar& pv = vars_.at(key);
    if (--pv.refs > 0) continue;  // merged into a later keyframe: it stays
    if (!graph_.HasVariable(key)) continue;
    (graph_.IsConstant(key) ? removed_const : removed_free).push_back(key);
  }

  if (options_.marginalization.strategy == marginalization::MarginalizationStrategy::kDrop) {
    for (const auto& k : removed_free) graph_.RemoveVariable(k);
    for (const auto& k : removed_const) graph_.RemoveVariable(k);
  } else {
    std::vector<VariableKey> removed = removed_free;
    removed.insert(removed.end(), removed_const.begin(), removed_const.end());
    std::vector<marginalization::FactorView> views = graph_.ViewsOfFactorsTouching(removed);
    if (Fej()) {
      for (auto& v : views) v.linearization_points = first_estimates_.PointsFor(v.keys);
    }
    if (!views.empty() && !removed_free.empty()) {
      marginalization::MarginalizationTransaction tx =
          marginalization::Marginalize(views, removed_free, options_.marginalization);
      for (FactorId f : tx.removed_factors) {
        if (graph_.HasFactor(f)) graph_.RemoveFactor(f);
      }
      for (const auto& k : removed_free) graph_.RemoveVariable(k);
      for (const auto& k : removed_const) graph_.RemoveVariable(k);
      for (const auto& k : removed_free) first_estimates_.Forget(k);
      if (tx.prior && !tx.prior->keys.empty()) {
        prior_factor_ =
            graph_.AddFactor(FactorKind::kMarginalPrior,
                             std::make_unique<marginalization::MarginalPriorFactor>(*tx.prior),
                             nullptr, tx.prior->keys);
        if (Fej()) {
          // Newly fixed first estimates: re-linearize their factors there.
          for (const auto& key : first_estimates_.Record(*tx.prior)) {
            for (FactorId f : graph_.FactorsOf(key)) {
              if (f == *prior_factor_) continue;
              const auto keys = *graph_.Factor(f).keys;
              graph_.TransformCost(f, [&](std::unique_ptr<ceres::CostFunction> c) {
                return std::make_unique<marginalization::FejCostFunction>(
                    std::move(c), first_estimates_.PointsFor(keys));
              });
            }
          }
        }
      }
    } else {
      for (const auto& k : removed_free) graph_.RemoveVariable(k);
      for (const auto& k : removed_const) graph_.RemoveVariable(k);
    }
  }
  for (const auto& [d, key] : oldest.var) {
    if (vars_.count(key) && vars_.at(key).refs <= 0) vars_.erase(key);
  }
  window_.pop_front();
  // Factor ids in the remaining window may point at factors folded away.
  if (prior_factor_ && !graph_.HasFactor(*prior_factor_)) prior_factor_.reset();
  PruneStacks();
}

}  // namespace swarmfuse
