#include "estimator/association.h"

#include <algorithm>
#include <optional>
#include <set>

#include "estimator/window.h"

namespace swarmfuse {

std::vector<Detection> Association::Resolve(const std::vector<Detection>& detections,
                                            const std::map<DroneId, VioSample>& vio,
                                            const DroneStates& drones) const {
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
        if (disp <= options_.match_gate_m) pairs.push_back({disp, i, cand});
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

}  // namespace swarmfuse
