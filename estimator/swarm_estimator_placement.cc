// SwarmEstimator's detections and sightings (estimator/swarm_estimator.h):
// what it broadcasts of its own anonymous detections, the sightings it keeps
// for the initialization, and the placement of new drones, one at a time or
// the last two together.
#include <algorithm>
#include <utility>

#include "estimator/swarm_estimator.h"

namespace swarmfuse {

void SwarmEstimator::QueueOutgoing(const std::vector<Detection>& raw,
                                   const std::vector<Detection>& resolved) {
  if (!options_.association.broadcast_labels) return;
  // Once k has placed a drone, a detection it leaves unlabelled is its
  // refusal (clutter, or a drone it cannot tell yet): not sent, so that no
  // one labels what the observer refused. Before, it cannot judge: the
  // others may label it.
  const bool judges = drones_.AnyInitialized();
  for (const Detection& d : raw) {
    if (d.observer != options_.self || d.target != kAnonymousDrone) continue;
    Detection out = d;
    // The labelled copy is the same detection with a target: same stamp,
    // track and position (a copy, so compared exactly).
    for (const Detection& r : resolved) {
      if (r.observer == d.observer && r.t == d.t && r.track_id == d.track_id && r.p == d.p) {
        out.target = r.target;
      }
    }
    if (out.target != kAnonymousDrone || !judges) outgoing_.push_back(out);
  }
}

std::vector<Detection> SwarmEstimator::TakeOutgoingDetections() {
  return std::exchange(outgoing_, {});
}

void SwarmEstimator::KeepSightings(const Frame& frame, const std::vector<Detection>& unresolved) {
  if (!options_.init.use_sightings) return;
  const Time oldest = window_.empty() ? frame.t : window_.front().t;
  sightings_.erase(std::remove_if(sightings_.begin(), sightings_.end(),
                                  [&](const CandidateSighting& s) { return s.t < oldest; }),
                   sightings_.end());
  if (options_.init.uses_uwb) {
    for (const UwbRange& r : frame.ranges) {
      double scaled = r.range_m;
      const double bias = factors_.RangeBias(r.from, r.to, r.range_m, &scaled);
      latest_range_[{std::min(r.from, r.to), std::max(r.from, r.to)}] = {r.t, scaled - bias};
    }
  }
  for (const Detection& d : unresolved) {
    if (d.observer != options_.self && drones_.IsInitialized(d.observer)) continue;
    CandidateSighting s{d.t, d.observer, d.p, d.cov, {}, {}};
    // Every drone's VIO pose at the detection, a frame period from the frame.
    for (const auto& [id, v] : frame.vio) {
      const Pose4 p = ToPose4(v);
      s.vio[id] = Pose4(p.p() + v.v * (d.t - v.t), p.yaw());
      auto r = latest_range_.find({std::min(id, d.observer), std::max(id, d.observer)});
      if (id != d.observer && r != latest_range_.end() &&
          std::abs(r->second.first - d.t) <= options_.init.sighting_range_age_s) {
        s.range[id] = r->second.second;
      }
    }
    sightings_.push_back(std::move(s));
  }
}

void SwarmEstimator::AttachSightings(DroneId drone, const std::vector<size_t>& explained) {
  for (size_t i : explained) {
    const CandidateSighting& s = sightings_[i];
    const DroneId other = s.observer == options_.self ? drone : options_.self;
    // The newest keyframe at or before the sighting with both drones.
    Keyframe* kf = nullptr;
    for (auto& k : window_.keyframes()) {
      if (k.t <= s.t + 1e-9 && k.var.count(s.observer) && k.var.count(other)) kf = &k;
    }
    if (!kf) continue;
    Detection d;
    d.t = s.t;
    d.observer = s.observer;
    d.target = other;
    d.p = s.z;
    d.cov = s.cov;
    factors_.MoveLateDetectionOnto(*kf, d, s.vio.at(s.observer), s.vio.at(other));
  }
}

void SwarmEstimator::ForgetPlacedSightings() {
  for (const auto& [d, st] : drones_.all()) {
    if (st.initialized && d != options_.self) ForgetExplained(d, st.alignment);
  }
}

void SwarmEstimator::ForgetExplained(DroneId drone, const Pose4& alignment) {
  // One pass, not an erase per index: this runs every keyframe while a
  // drone is unplaced, over thousands of sightings.
  const std::vector<size_t> explained = initializer_.ExplainedBy(drone, alignment, sightings_);
  std::vector<bool> drop(sightings_.size(), false);
  for (size_t i : explained) drop[i] = true;
  size_t kept = 0;
  for (size_t i = 0; i < sightings_.size(); ++i) {
    if (drop[i]) continue;
    if (kept != i) sightings_[kept] = std::move(sightings_[i]);  // no self-move
    ++kept;
  }
  sightings_.resize(kept);
}

void SwarmEstimator::TryInitialize(DroneId drone, Time t) {
  // The initializer uses only the sightings that can be of nothing but
  // `drone` (else, in a symmetric swarm, another drone's sightings support a
  // wrong alignment as well as the drone's own support the right one).
  const std::optional<InitResult> r =
      initializer_.TryAlignment(drone, t, window_, graph_, drones_, sightings_);
  if (r) Place(drone, t, *r);
}

void SwarmEstimator::TryJointInitialize(Time t) {
  if (!options_.init.joint_pairs) return;
  std::vector<DroneId> unplaced;
  for (DroneId d : seen_) {
    if (!IsInitialized(d)) unplaced.push_back(d);
  }
  if (unplaced.size() != 2) return;
  const std::optional<JointPlacement> r = joint_.TryPair(unplaced[0], unplaced[1], t, initializer_,
                                                         window_, graph_, drones_, sightings_);
  if (!r) return;
  // Both attached before either is forgotten: the indices are into sightings_.
  for (int i = 0; i < 2; ++i) AttachSightings(r->drones[i], r->results[i].explained);
  for (int i = 0; i < 2; ++i)
    Place(r->drones[i], t, InitResult{r->results[i].alignment, r->results[i].normalized_cost, {}});
}

void SwarmEstimator::Place(DroneId drone, Time t, const InitResult& r) {
  const bool reinit = drones_[drone].reinit_pending;
  AttachSightings(drone, r.explained);
  ForgetExplained(drone, r.alignment);
  InstallDrone(drone, r.alignment);
  telemetry_.RecordInit(t, drone, reinit, r.normalized_cost);
}

}  // namespace swarmfuse
