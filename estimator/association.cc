#include "estimator/association.h"

#include <algorithm>
#include <limits>
#include <optional>
#include <set>

#include "estimator/window.h"

namespace swarmfuse {

std::vector<Detection> Association::Resolve(const std::vector<Detection>& detections,
                                            const std::map<DroneId, VioSample>& vio,
                                            const DroneStates& drones,
                                            std::vector<Detection>* unresolved) {
  std::vector<Detection> out;
  std::map<DroneId, std::vector<Detection>> anon;
  for (const auto& d : detections) {
    if (d.target == kAnonymousDrone) {
      anon[d.observer].push_back(d);
    } else {
      out.push_back(d);
    }
  }
  auto predicted = [&](DroneId d) -> std::optional<Pose4> {
    auto it = vio.find(d);
    if (it == vio.end() || !drones.IsInitialized(d)) return std::nullopt;
    return *drones.Alignment(d) * ToPose4(it->second);
  };
  for (auto& [obs, list] : anon) {
    const auto p_obs = predicted(obs);
    if (!p_obs) {  // before initialization anonymous detections are ignored
      counters_.unplaced += list.size();
      if (unresolved) unresolved->insert(unresolved->end(), list.begin(), list.end());
      continue;
    }
    std::map<DroneId, Eigen::Vector3d> candidates;
    for (const auto& [cand, s] : vio) {
      if (cand == obs) continue;
      if (const auto p = predicted(cand)) candidates[cand] = p_obs->TransformTo(p->p());
    }
    ResolveObserver(obs, list, candidates, &out, unresolved);
  }
  return out;
}

void Association::ResolveObserver(DroneId obs, const std::vector<Detection>& list,
                                  const std::map<DroneId, Eigen::Vector3d>& candidates,
                                  std::vector<Detection>* out, std::vector<Detection>* unresolved) {
  struct Pair {
    double disparity;
    size_t det;
    DroneId target;
  };
  // Every (detection, candidate) disparity under the gate, and each
  // detection's best one.
  std::vector<Pair> pairs;
  std::vector<double> best(list.size(), std::numeric_limits<double>::infinity());
  for (size_t i = 0; i < list.size(); ++i) {
    for (const auto& [cand, p] : candidates) {
      const double disp = (p - list[i].p).norm();
      if (disp > options_.match_gate_m) continue;
      pairs.push_back({disp, i, cand});
      best[i] = std::min(best[i], disp);
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return a.disparity < b.disparity || (a.disparity == b.disparity && a.target < b.target);
  });
  std::vector<bool> used_det(list.size(), false);
  std::set<DroneId> used_target;
  // Kept labels first (least disparity first), then the others by least
  // disparity: one-to-one per observer and frame.
  for (int pass = 0; pass < 2; ++pass) {
    for (const Pair& p : pairs) {
      if (used_det[p.det] || used_target.count(p.target)) continue;
      const Detection& d = list[p.det];
      const auto track = tracks_.find({obs, d.track_id});
      const bool labelled = d.track_id != kNoTrack && track != tracks_.end() &&
                            track->second.drone != kAnonymousDrone;
      const bool keep = labelled && track->second.drone == p.target &&
                        p.disparity <= best[p.det] + options_.relabel_margin_m;
      if (pass == 0 && !keep) continue;
      used_det[p.det] = true;
      used_target.insert(p.target);
      Detection labelled_det = d;
      labelled_det.target = p.target;
      out->push_back(labelled_det);
      Record(d, p.target, keep);
    }
  }
  for (size_t i = 0; i < list.size(); ++i) {
    if (used_det[i]) continue;
    Record(list[i], kAnonymousDrone, false);
    if (unresolved) unresolved->push_back(list[i]);
  }
  // Forget the labels of tracks that ended.
  const Time now = list.empty() ? 0.0 : list.back().t;
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    const bool stale =
        it->first.first == obs && now - it->second.last_seen > options_.forget_track_after_s;
    it = stale ? tracks_.erase(it) : std::next(it);
  }
}

void Association::Record(const Detection& d, DroneId label, bool kept) {
  if (label == kAnonymousDrone) {
    ++counters_.refused;
  } else if (kept) {
    ++counters_.kept;
  } else {
    ++counters_.matched;
  }
  if (d.track_id != kNoTrack) {
    TrackLabel& t = tracks_[{d.observer, d.track_id}];
    if (label != kAnonymousDrone && t.drone != kAnonymousDrone && t.drone != label) {
      ++counters_.relabelled;
    }
    // A refused box keeps its track's label: the next box may fit again.
    if (label != kAnonymousDrone) t.drone = label;
    t.last_seen = d.t;
  }
  labels_.push_back({0, d.t, d.observer, d.track_id, label, kept});
}

}  // namespace swarmfuse
