#include "estimator/joint_initializer.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "estimator/alignment_cost.h"
#include "estimator/joint_alignment_cost.h"
#include "factors/detection_factor.h"
#include "factors/uwb_range_factor.h"

namespace swarmfuse {
namespace {

// Sightings this close in time are of one image of each drone's camera.
constexpr double kSameFrameS = 0.03;
// Starts from at most this many of k's images, this many sightings each.
constexpr size_t kStartFrames = 3;
constexpr size_t kSightingsPerFrame = 4;

// The alignment that puts VIO pose V at position p with heading `yaw`.
Pose4 Placing(const Pose4& V, const Eigen::Vector3d& p, double yaw) {
  const double T_yaw = WrapAngle(yaw - V.yaw());
  return Pose4(p - YawRotation(T_yaw) * V.p(), T_yaw);
}

// The headings of drone d at p that its own sightings of one image (at t)
// give, each taken as of one of `targets` (positions in k's frame): a
// sighting z of q says R(ψ)ᵀ(q − p) = z in the yaw-aligned frame.
std::vector<double> HeadingsSeen(DroneId d, Time t, const Eigen::Vector3d& p,
                                 const std::vector<Eigen::Vector3d>& targets,
                                 const std::vector<CandidateSighting>& sightings) {
  std::vector<double> out;
  for (const CandidateSighting& s : sightings) {
    if (s.observer != d || std::abs(s.t - t) > kSameFrameS || s.z.head<2>().norm() < 0.1) continue;
    for (const Eigen::Vector3d& q : targets) {
      const Eigen::Vector3d w = q - p;
      if (w.head<2>().norm() < 0.1) continue;
      out.push_back(std::atan2(w.y(), w.x()) - std::atan2(s.z.y(), s.z.x()));
    }
  }
  return out;
}

// Joint starts from images in which k sees two drones: one is a and the
// other b (both ways), each at the heading its own sightings of the same
// instant give it. Where the drones see each other and k, the right start
// is among them, which random starts may miss.
std::vector<std::array<Pose4, 2>> SightingStarts(DroneId self, DroneId a, DroneId b,
                                                 const std::vector<CandidateSighting>& sightings) {
  std::map<Time, std::vector<size_t>> images;  // k's sightings by time
  for (size_t i = 0; i < sightings.size(); ++i) {
    const CandidateSighting& s = sightings[i];
    if (s.observer == self && s.vio.count(self) && s.vio.count(a) && s.vio.count(b)) {
      if (images[s.t].size() < kSightingsPerFrame) images[s.t].push_back(i);
    }
  }
  std::vector<const std::vector<size_t>*> pairs;
  for (const auto& [t, list] : images) {
    if (list.size() >= 2) pairs.push_back(&list);
  }
  std::vector<std::array<Pose4, 2>> starts;
  const size_t n = std::min(kStartFrames, pairs.size());
  for (size_t f = 0; f < n; ++f) {
    const std::vector<size_t>& list = *pairs[n > 1 ? f * (pairs.size() - 1) / (n - 1) : 0];
    for (size_t i : list) {
      for (size_t j : list) {
        if (i == j) continue;
        const CandidateSighting &si = sightings[i], &sj = sightings[j];
        const Pose4& K = si.vio.at(self);
        const Eigen::Vector3d pa = K.TransformFrom(si.z), pb = K.TransformFrom(sj.z);
        for (double ya : HeadingsSeen(a, si.t, pa, {K.p(), pb}, sightings)) {
          for (double yb : HeadingsSeen(b, si.t, pb, {K.p(), pa}, sightings)) {
            starts.push_back({Placing(si.vio.at(a), pa, ya), Placing(sj.vio.at(b), pb, yb)});
          }
        }
      }
    }
  }
  return starts;
}

}  // namespace

struct JointInitializer::Problem {
  std::array<DroneId, 2> drones{};
  std::vector<std::unique_ptr<ceres::CostFunction>> base;  // ranges and detections
  int base_residuals = 0;
  std::vector<std::unique_ptr<MaxMixtureCost>> sightings;
  std::array<std::unique_ptr<ceres::CostFunction>, 2> priors;  // KnownZ, on one block each

  // Block 0 or 1 for a or b, else -1.
  int Block(DroneId d) const { return d == drones[0] ? 0 : d == drones[1] ? 1 : -1; }
};

std::vector<size_t> JointInitializer::Usable(
    DroneId self, DroneId a, DroneId b, const std::vector<CandidateSighting>& sightings) const {
  std::vector<size_t> all;
  for (size_t k = 0; k < sightings.size(); ++k) {
    const CandidateSighting& s = sightings[k];
    const bool by = s.observer == self || s.observer == a || s.observer == b;
    if (by && s.vio.count(self) && s.vio.count(a) && s.vio.count(b)) all.push_back(k);
  }
  const size_t n = std::min<size_t>(all.size(), std::max(0, options_.max_sightings));
  std::vector<size_t> out;
  for (size_t j = 0; j < n; ++j) out.push_back(all[j * all.size() / n]);
  return out;
}

void JointInitializer::AddMeasurements(Problem* p, const AlignmentInitializer& single,
                                       const Window& window, const SlidingWindowGraph& graph,
                                       const DroneStates& drones) {
  for (const auto& kf : window) {
    // Drone d's pose at this keyframe: aligned (a, b), fixed (placed), or none.
    auto pose_of = [&](DroneId d) -> std::optional<JointPose> {
      auto v = kf.var.find(d);
      if (v == kf.var.end()) return std::nullopt;
      if (p->Block(d) >= 0) {
        return JointPose::Aligned(p->Block(d), ToPose4(window.anchor(v->second).vio));
      }
      if (!drones.IsInitialized(d) || !graph.HasVariable(v->second)) return std::nullopt;
      return JointPose::Fixed(graph.Value(v->second));
    };
    auto involved = [&](DroneId i, DroneId j) { return p->Block(i) >= 0 || p->Block(j) >= 0; };
    for (const auto& m : kf.ranges) {
      if (!single.UsesRanges() || !involved(m.i, m.j)) continue;
      const auto pi = pose_of(m.i), pj = pose_of(m.j);
      if (!pi || !pj) continue;
      p->base.push_back(
          std::make_unique<JointAlignmentCost>(std::make_unique<UwbRangeFactor>(m), *pi, *pj));
      p->base_residuals += 1;
    }
    for (const auto& m : kf.detections) {
      if (!involved(m.observer, m.target)) continue;
      const auto po = pose_of(m.observer);
      auto pt = pose_of(m.target);
      if (!po || !pt) continue;
      pt->pose = AtDetection(pt->pose, m.target_delta);
      p->base.push_back(std::make_unique<JointAlignmentCost>(
          std::make_unique<DetectionFactor>(m.z, m.covariance, m.sensor_offset), *po, *pt));
      p->base_residuals += 3;
    }
  }
}

void JointInitializer::AddSightings(Problem* p, DroneId self,
                                    const std::vector<CandidateSighting>& sightings,
                                    const std::vector<size_t>& usable, const DroneStates& drones) {
  for (size_t k : usable) {
    const CandidateSighting& s = sightings[k];
    auto pose_of = [&](DroneId d) -> std::optional<JointPose> {
      if (p->Block(d) >= 0) return JointPose::Aligned(p->Block(d), s.vio.at(d));
      const std::optional<Pose4> T = drones.Alignment(d);  // the identity for k
      if (!T) return std::nullopt;
      return JointPose::Fixed(*T * s.vio.at(d));
    };
    const std::optional<JointPose> observer = pose_of(s.observer);
    std::vector<std::unique_ptr<JointAlignmentCost>> components;
    for (const auto& [d, V] : s.vio) {
      if (d == s.observer) continue;
      // k tried its sightings against every placed drone already.
      if (s.observer == self && p->Block(d) < 0) continue;
      const std::optional<JointPose> target = pose_of(d);
      if (!observer || !target) continue;
      components.push_back(std::make_unique<JointAlignmentCost>(
          std::make_unique<DetectionFactor>(s.z, s.cov, Eigen::Vector3d::Zero()), *observer,
          *target));
    }
    if (!components.empty())
      p->sightings.push_back(std::make_unique<MaxMixtureCost>(std::move(components)));
  }
}

JointInitializer::Fit JointInitializer::Solve(const Problem& p, const Pose4& Ta, const Pose4& Tb) {
  std::array<std::array<double, 4>, 2> x;
  Ta.ToArray(x[0].data());
  Tb.ToArray(x[1].data());
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  std::vector<ceres::ResidualBlockId> base_blocks;
  for (const auto& c : p.base) {
    base_blocks.push_back(problem.AddResidualBlock(
        c.get(), new ceres::CauchyLoss(kTrialCauchyScale), x[0].data(), x[1].data()));
  }
  for (const auto& c : p.sightings) {
    problem.AddResidualBlock(c.get(), new ceres::CauchyLoss(kTrialCauchyScale), x[0].data(),
                             x[1].data());
  }
  for (int i = 0; i < 2; ++i) {
    if (p.priors[i])
      base_blocks.push_back(problem.AddResidualBlock(p.priors[i].get(), nullptr, x[i].data()));
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;  // 8 unknowns
  so.max_num_iterations = kTrialMaxIterations;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  double base_cost = 0.0;
  ceres::Problem::EvaluateOptions eo;
  eo.residual_blocks = base_blocks;
  if (!base_blocks.empty()) problem.Evaluate(eo, &base_cost, nullptr, nullptr, nullptr);
  return {{Pose4::FromArray(x[0].data()), Pose4::FromArray(x[1].data())},
          summary.final_cost,
          base_cost};
}

std::pair<int, double> JointInitializer::Inliers(const Problem& p, const Fit& fit) {
  double x[2][4];
  fit.T[0].ToArray(x[0]);
  fit.T[1].ToArray(x[1]);
  const double* params[2] = {x[0], x[1]};
  int n = 0;
  double cost = 0.0;
  for (const auto& c : p.sightings) {
    double r[3];
    if (!c->Evaluate(params, r, nullptr)) continue;
    const double chi2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    if (chi2 > kSightingInlierChi2) continue;
    ++n;
    cost += 0.5 * kTrialCauchyScale * std::log1p(chi2 / kTrialCauchyScale);  // as in the fit
  }
  return {n, cost};
}

std::optional<double> JointInitializer::Accepted(const Problem& p, const std::vector<Fit>& fits,
                                                 AlignmentInitializer& single,
                                                 const Window& window) const {
  const Fit& best = fits.front();
  const auto [n_in, in_cost] = Inliers(p, best);
  if (n_in < options_.min_sighting_inlier_share * p.sightings.size()) return std::nullopt;
  int residuals = p.base_residuals + 3 * n_in;
  for (const auto& prior : p.priors) residuals += prior ? 1 : 0;
  const double normalized = 2.0 * (best.base_cost + in_cost) / std::max(1, residuals);
  if (normalized > options_.max_normalized_cost) return std::nullopt;
  for (size_t i = 1; i < fits.size(); ++i) {
    if (!(fits[i].cost < options_.ambiguity_ratio * best.cost)) break;
    for (int d = 0; d < 2; ++d) {
      if (single.DistinctPlacements(p.drones[d], fits[i].T[d], best.T[d], window)) {
        return std::nullopt;  // ambiguous
      }
    }
  }
  return normalized;
}

std::optional<JointPlacement> JointInitializer::TryPair(
    DroneId a, DroneId b, Time t, AlignmentInitializer& single, const Window& window,
    const SlidingWindowGraph& graph, const DroneStates& drones,
    const std::vector<CandidateSighting>& sightings) {
  if (last_attempt_ && t - *last_attempt_ < options_.retry_interval_s) return std::nullopt;
  const DroneId self = single.self();
  const std::vector<size_t> usable = Usable(self, a, b, sightings);
  if (static_cast<int>(usable.size()) < options_.min_sightings) return std::nullopt;
  last_attempt_ = t;
  const size_t n = std::max(1, options_.joint_candidates);
  const std::vector<Pose4> ca = single.CandidateAlignments(a, window, graph, drones, sightings, n);
  const std::vector<Pose4> cb = single.CandidateAlignments(b, window, graph, drones, sightings, n);
  if (ca.empty() || cb.empty()) return std::nullopt;

  Problem p;
  p.drones = {a, b};
  AddMeasurements(&p, single, window, graph, drones);
  AddSightings(&p, self, sightings, usable, drones);
  p.priors = {single.HeightPrior(a), single.HeightPrior(b)};
  std::vector<Fit> fits;
  for (const Pose4& Ta : ca) {
    for (const Pose4& Tb : cb) fits.push_back(Solve(p, Ta, Tb));
  }
  for (const auto& [Ta, Tb] : SightingStarts(self, a, b, sightings))
    fits.push_back(Solve(p, Ta, Tb));
  std::sort(fits.begin(), fits.end(), [](const Fit& x, const Fit& y) { return x.cost < y.cost; });
  const std::optional<double> normalized = Accepted(p, fits, single, window);
  if (!normalized) return std::nullopt;

  JointPlacement out;
  out.drones = {a, b};
  std::set<size_t> taken;  // a sighting becomes one drone's detection, not two
  for (int i = 0; i < 2; ++i) {
    const DroneId d = out.drones[i];
    std::vector<size_t> explained;
    int own = 0;
    for (size_t k : single.ExplainedBy(d, fits.front().T[i], sightings)) {
      if (!taken.insert(k).second) continue;
      explained.push_back(k);
      own += sightings[k].observer == d;
    }
    // A drone that has not moved has a yaw only its own sightings of k see.
    if (!single.YawObservable(d, window) && own < options_.min_detections) return std::nullopt;
    out.results[i] = InitResult{fits.front().T[i], *normalized, std::move(explained)};
  }
  return out;
}

}  // namespace swarmfuse
