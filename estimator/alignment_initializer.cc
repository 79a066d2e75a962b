#include "estimator/alignment_initializer.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <tuple>

#include "factors/detection_factor.h"
#include "factors/uwb_range_factor.h"

namespace swarmfuse {
namespace {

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

}  // namespace

// Constraints between `drone` and drones already placed in k's frame.
struct AlignmentInitializer::Constraints {
  std::vector<std::unique_ptr<AlignmentCost>> costs;
  int n_ranges = 0, n_dets = 0;
  double motion_self = 0, motion_drone = 0;
  const Keyframe* ref = nullptr;                    // the newest keyframe with the drone
  std::optional<Eigen::Vector3d> det_anchor_world;  // a detection's position of `drone`
  std::optional<Pose4> det_anchor_vio;
  // costs[first_sighting..] are sightings; their positions of `drone` by k
  // (world, with the drone's VIO pose then) seed translation starts.
  size_t first_sighting = 0;
  std::vector<size_t> sighting_index;  // of each sighting cost, into the sightings
  std::vector<std::pair<Eigen::Vector3d, Pose4>> sighting_starts;
  // Added to the z of the placed partners' poses (TestMirror's hypothesis).
  std::map<DroneId, double> partner_z_shift;

  Pose4 Partner(const SlidingWindowGraph& graph, const VariableKey& key) const {
    const Pose4 P = graph.Value(key);
    const auto s = partner_z_shift.find(key.drone);
    if (s == partner_z_shift.end()) return P;
    return Pose4(P.p() + Eigen::Vector3d(0, 0, s->second), P.yaw());
  }
};

AlignmentInitializer::AlignmentInitializer(DroneId self, InitializationOptions options,
                                           InitSensors sensors)
    : self_(self),
      options_(std::move(options)),
      sensors_(sensors),
      rng_(options_.seed * 7919 + self) {}

void AlignmentInitializer::GatherRanges(DroneId drone, const Keyframe& kf, const Pose4& V,
                                        const SlidingWindowGraph& graph, const DroneStates& drones,
                                        Constraints* c) const {
  for (const auto& m : kf.ranges) {
    if (m.i != drone && m.j != drone) continue;
    const DroneId other = m.i == drone ? m.j : m.i;
    if (!drones.IsInitialized(other) || !graph.HasVariable(kf.var.at(other))) continue;
    c->costs.push_back(std::make_unique<AlignmentCost>(std::make_unique<UwbRangeFactor>(m),
                                                       m.i == drone ? 0 : 1, V,
                                                       c->Partner(graph, kf.var.at(other))));
    ++c->n_ranges;
  }
}

void AlignmentInitializer::GatherDetections(DroneId drone, const Keyframe& kf, const Pose4& V,
                                            const SlidingWindowGraph& graph,
                                            const DroneStates& drones, Constraints* c) const {
  for (const auto& m : kf.detections) {
    if (m.observer != drone && m.target != drone) continue;
    const DroneId other = m.observer == drone ? m.target : m.observer;
    if (!drones.IsInitialized(other) || !graph.HasVariable(kf.var.at(other))) continue;
    // The target's pose at the detection's own time, rather than at its
    // keyframe (as the factors do, with the yaw).
    const Pose4 P_other = c->Partner(graph, kf.var.at(other));
    const bool is_target = m.target == drone;
    const Pose4 V_det = is_target ? AtDetection(V, m.target_delta) : V;
    const Pose4 P_other_det = is_target ? P_other : AtDetection(P_other, m.target_delta);
    c->costs.push_back(std::make_unique<AlignmentCost>(
        std::make_unique<DetectionFactor>(m.z, m.covariance, m.sensor_offset), is_target ? 1 : 0,
        V_det, P_other_det));
    ++c->n_dets;
    if (is_target && !c->det_anchor_world) {
      c->det_anchor_world = P_other.TransformFrom(m.z);
      c->det_anchor_vio = V_det;
    }
  }
}

bool AlignmentInitializer::Connects(const CandidateSighting& s, DroneId drone) const {
  return (s.observer == self_ || s.observer == drone) && s.vio.count(self_) && s.vio.count(drone);
}

bool AlignmentInitializer::OnlyOf(const CandidateSighting& s, DroneId drone,
                                  const DroneStates& drones) const {
  if (!Connects(s, drone)) return false;
  const DroneId target = s.observer == self_ ? drone : self_;
  const double gate = options_.sighting_range_gate_m;
  auto to_target = s.range.find(target);
  for (const auto& [d, pose] : s.vio) {
    if (d == s.observer || d == target) continue;
    // k's own sightings were tried against every placed drone already.
    if (s.observer == self_ && drones.IsInitialized(d)) continue;
    // The drone's own sightings could be of any other drone, which k cannot
    // check: with a wrong label, they would install a wrong yaw.
    if (s.observer != self_) return false;
    // A rival d: the sighting's distance must agree with the target's range
    // and be nearer to it than to d's by the margin.
    auto to_rival = s.range.find(d);
    if (to_target == s.range.end() || to_rival == s.range.end()) return false;
    const double off_target = std::abs(to_target->second - s.z.norm());
    const double off_rival = std::abs(to_rival->second - s.z.norm());
    if (off_target > gate || off_rival - off_target < options_.sighting_range_margin_m) {
      return false;
    }
  }
  return true;
}

std::vector<size_t> AlignmentInitializer::Usable(DroneId drone,
                                                 const std::vector<CandidateSighting>& sightings,
                                                 const DroneStates& drones) const {
  std::vector<size_t> usable;
  if (!options_.use_sightings) return usable;
  for (size_t k = 0; k < sightings.size(); ++k) {
    if (OnlyOf(sightings[k], drone, drones)) usable.push_back(k);
  }
  return usable;
}

std::optional<double> AlignmentInitializer::SightingChi2(const CandidateSighting& s, DroneId drone,
                                                         const Pose4& T) const {
  if (!Connects(s, drone)) return std::nullopt;
  // The trials' own residual: the detection factor, whitened.
  double observer[4], target[4];
  const Pose4 P_drone = T * s.vio.at(drone);
  (s.observer == self_ ? s.vio.at(self_) : P_drone).ToArray(observer);
  (s.observer == self_ ? P_drone : s.vio.at(self_)).ToArray(target);
  const double* params[2] = {observer, target};
  double r[3];
  const DetectionFactor factor(s.z, s.cov, Eigen::Vector3d::Zero());
  if (!factor.Evaluate(params, r, nullptr)) return std::nullopt;
  return r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
}

void AlignmentInitializer::GatherSightings(DroneId drone,
                                           const std::vector<CandidateSighting>& sightings,
                                           const std::vector<size_t>& usable,
                                           Constraints* c) const {
  c->first_sighting = c->costs.size();
  const size_t n = std::min<size_t>(usable.size(), std::max(0, options_.max_sightings));
  for (size_t j = 0; j < n; ++j) {
    const size_t k = usable[j * usable.size() / n];
    const CandidateSighting& s = sightings[k];
    const Pose4& self = s.vio.at(self_);
    const Pose4& other = s.vio.at(drone);
    const bool by_self = s.observer == self_;
    // By k: the drone is the target (block 1); by the drone: its observer.
    c->costs.push_back(std::make_unique<AlignmentCost>(
        std::make_unique<DetectionFactor>(s.z, s.cov, Eigen::Vector3d::Zero()), by_self ? 1 : 0,
        other, self));
    c->sighting_index.push_back(k);
    if (by_self) c->sighting_starts.emplace_back(self.TransformFrom(s.z), other);
  }
}

std::pair<std::vector<size_t>, double> AlignmentInitializer::SightingInliers(
    DroneId drone, const Constraints& c, const Pose4& T,
    const std::vector<CandidateSighting>& sightings) const {
  std::vector<size_t> inliers;
  double cost = 0.0;
  for (size_t k : c.sighting_index) {
    const std::optional<double> chi2 = SightingChi2(sightings[k], drone, T);
    if (!chi2 || *chi2 > kSightingInlierChi2) continue;
    inliers.push_back(k);
    cost += 0.5 * kTrialCauchyScale * std::log1p(*chi2 / kTrialCauchyScale);  // as in the trials
  }
  return {inliers, cost};
}

std::vector<size_t> AlignmentInitializer::ExplainedSightings(
    DroneId drone, const Pose4& T, const std::vector<CandidateSighting>& sightings,
    const std::vector<size_t>& usable) const {
  std::vector<size_t> out;
  for (size_t k : usable) {
    const std::optional<double> chi2 = SightingChi2(sightings[k], drone, T);
    if (chi2 && *chi2 <= kSightingInlierChi2) out.push_back(k);
  }
  return out;
}

std::vector<size_t> AlignmentInitializer::ExplainedBy(
    DroneId drone, const Pose4& T, const std::vector<CandidateSighting>& sightings) const {
  std::vector<size_t> all(sightings.size());
  for (size_t k = 0; k < all.size(); ++k) all[k] = k;
  return ExplainedSightings(drone, T, sightings, all);
}

AlignmentInitializer::Constraints AlignmentInitializer::Gather(
    DroneId drone, const Window& window, const SlidingWindowGraph& graph, const DroneStates& drones,
    std::map<DroneId, double> z_shift) const {
  Constraints c;
  c.partner_z_shift = std::move(z_shift);
  for (const auto& kf : window) {
    if (!kf.var.count(drone)) continue;
    if (c.ref) {
      c.motion_drone += (kf.vio.at(drone).p - c.ref->vio.at(drone).p).norm();
      c.motion_self += (kf.vio.at(self_).p - c.ref->vio.at(self_).p).norm();
    }
    c.ref = &kf;
    const Pose4 V = ToPose4(window.anchor(kf.var.at(drone)).vio);
    if (sensors_.ranges || options_.uses_uwb) GatherRanges(drone, kf, V, graph, drones, &c);
    if (sensors_.detections) GatherDetections(drone, kf, V, graph, drones, &c);
  }
  return c;
}

std::optional<double> AlignmentInitializer::KnownZ(DroneId drone) const {
  const auto& ho = options_.height_offsets;
  auto oi = ho.find(drone), ok = ho.find(self_);
  if (oi != ho.end() && ok != ho.end()) return oi->second - ok->second;
  // A height sensor gives the same reference: drone d's height above the
  // floor is z_d^vio − f_d, so o_d = −f_d and T.z = o_i − o_k = f_k − f_i.
  // The height prior then picks the side of the z mirror by measurement.
  auto fi = floors_.find(drone), fk = floors_.find(self_);
  if (fi == floors_.end() || fk == floors_.end()) return std::nullopt;
  return fk->second - fi->second;
}

std::unique_ptr<ceres::CostFunction> AlignmentInitializer::HeightPrior(DroneId drone) const {
  const std::optional<double> known_z = KnownZ(drone);
  if (!known_z) return nullptr;
  if (!(options_.height_sigma_m > 0))
    throw std::invalid_argument("init.height_sigma_m must be > 0");
  return std::make_unique<ceres::AutoDiffCostFunction<AlignmentHeightPrior, 1, 4>>(
      new AlignmentHeightPrior(*known_z, options_.height_sigma_m));
}

AlignmentInitializer::Trial AlignmentInitializer::SolveTrial(const Constraints& c,
                                                             std::array<double, 4> x,
                                                             ceres::CostFunction* height_prior,
                                                             std::optional<ZBound> z_bound) {
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  std::vector<ceres::ResidualBlockId> base_blocks;
  for (size_t i = 0; i < c.costs.size(); ++i) {
    const ceres::ResidualBlockId id = problem.AddResidualBlock(
        c.costs[i].get(), new ceres::CauchyLoss(kTrialCauchyScale), x.data());
    if (i < c.first_sighting) base_blocks.push_back(id);
  }
  if (height_prior)
    base_blocks.push_back(problem.AddResidualBlock(height_prior, nullptr, x.data()));
  if (z_bound && z_bound->below) problem.SetParameterUpperBound(x.data(), 2, z_bound->z);
  if (z_bound && !z_bound->below) problem.SetParameterLowerBound(x.data(), 2, z_bound->z);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;  // 4 unknowns: dense is exact and fastest
  so.max_num_iterations = kTrialMaxIterations;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  double base_cost = summary.final_cost;
  if (c.first_sighting < c.costs.size()) {
    ceres::Problem::EvaluateOptions eo;
    eo.residual_blocks = base_blocks;
    problem.Evaluate(eo, &base_cost, nullptr, nullptr, nullptr);
  }
  return {Pose4(x[0], x[1], x[2], x[3]), summary.final_cost, base_cost};
}

std::vector<AlignmentInitializer::Trial> AlignmentInitializer::RunTrials(DroneId drone,
                                                                         const Constraints& c,
                                                                         const Window& window,
                                                                         int translation_trials) {
  const auto& io = options_;
  std::vector<Trial> trials;
  const int n_yaw = io.small_yaw_assumption ? 1 : std::max(1, io.yaw_hypotheses);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Keyframe& ref = *c.ref;
  const Pose4 P_self_ref = ToPose4(ref.vio.at(self_));
  const Pose4 V_ref = ToPose4(window.anchor(ref.var.at(drone)).vio);
  double ref_range = 2.0;
  for (const auto& m : ref.ranges) {
    if ((m.i == drone && m.j == self_) || (m.j == drone && m.i == self_)) {
      ref_range = m.range_m - m.bias_m;
    }
  }
  const std::optional<double> known_z = KnownZ(drone);
  const std::unique_ptr<ceres::CostFunction> height_prior = HeightPrior(drone);
  for (int h = 0; h < n_yaw; ++h) {
    const double yaw0 = io.small_yaw_assumption ? 0.0 : -M_PI + (h + 0.5) * 2.0 * M_PI / n_yaw;
    const int n_trans =
        c.det_anchor_world
            ? 1
            : std::max(1, translation_trials < 0 ? io.translation_trials : translation_trials);
    const size_t n_seen = c.sighting_starts.size();
    for (int k = 0; k < n_trans; ++k) {
      Eigen::Vector3d p_start;
      Pose4 V0 = V_ref;
      if (c.det_anchor_world) {
        p_start = *c.det_anchor_world;
        V0 = *c.det_anchor_vio;
      } else if (n_seen > 0) {  // spread over the sightings
        std::tie(p_start, V0) = c.sighting_starts[(k * n_seen) / n_trans];
      } else {
        Eigen::Vector3d u(unit(rng_), unit(rng_), 0.3 * unit(rng_));
        p_start = P_self_ref.p() + ref_range * u.normalized();
      }
      // yaw0 is the drone's heading in k's frame, so T.yaw = yaw0 − ψ(V0);
      // the small-yaw assumption is about the frames instead: T.yaw = 0.
      // Then T.p = p_start − R(T.yaw)·p(V0) puts T·V0 at p_start.
      const double T_yaw = io.small_yaw_assumption ? 0.0 : yaw0 - V0.yaw();
      const Eigen::Vector3d tp = p_start - YawRotation(T_yaw) * V0.p();
      trials.push_back(
          SolveTrial(c, {tp.x(), tp.y(), known_z ? *known_z : tp.z(), T_yaw}, height_prior.get()));
    }
  }
  std::sort(trials.begin(), trials.end(),
            [](const Trial& a, const Trial& b) { return a.cost < b.cost; });
  return trials;
}

std::vector<Pose4> AlignmentInitializer::WindowVio(DroneId drone, const Window& window) {
  std::vector<Pose4> V_window;
  for (const auto& kf : window) {
    auto v = kf.var.find(drone);
    if (v != kf.var.end()) V_window.push_back(ToPose4(window.anchor(v->second).vio));
  }
  return V_window;
}

bool AlignmentInitializer::Distinct(const Pose4& a, const Pose4& b,
                                    const std::vector<Pose4>& V_window, bool yaw_counts) const {
  // Compare where two alignments put the drone over its keyframes, not the
  // raw T (T.yaw and T.p trade off), and its yaw only if the drone moved.
  double pd = 0;
  for (const Pose4& V : V_window) pd = std::max(pd, ((a * V).p() - (b * V).p()).norm());
  const double yaw_d = std::abs(WrapAngle(a.yaw() - b.yaw()));
  return pd > options_.distinct_position_m || (yaw_counts && yaw_d > options_.distinct_yaw_rad);
}

std::optional<double> AlignmentInitializer::MirrorZ(const std::vector<Pose4>& V_window,
                                                    const Window& window) const {
  const std::vector<Pose4> K = WindowVio(self_, window);
  if (V_window.empty() || K.empty()) return std::nullopt;
  double vio_z = 0, plane = 0;
  for (const Pose4& V : V_window) vio_z += V.p().z();
  for (const Pose4& V : K) plane += V.p().z();
  return 2 * (plane / static_cast<double>(K.size()) - vio_z / static_cast<double>(V_window.size()));
}

std::vector<size_t> AlignmentInitializer::Hypotheses(DroneId drone,
                                                     const std::vector<Trial>& trials,
                                                     const Window& window) const {
  const std::vector<Pose4> V_window = WindowVio(drone, window);
  const bool yaw_counts = PositionSpan(V_window) >= options_.yaw_free_below_m;
  // A trial on the z mirror of one already counted is not another
  // hypothesis when the mirror test is on: that ambiguity is flagged and
  // resolved after the placement (TestMirror). Counting it would refuse
  // every placement the mirror is exact for (MURP's level antenna rings).
  std::optional<double> mirror_z;
  if (options_.mirror_check_interval_s >= 0 && !KnownZ(drone)) mirror_z = MirrorZ(V_window, window);
  std::vector<Pose4> counted;
  const auto count = [&](const Pose4& T) {
    counted.push_back(T);
    if (mirror_z) counted.push_back(Pose4(T.p().x(), T.p().y(), *mirror_z - T.p().z(), T.yaw()));
  };
  count(trials[0].T);
  std::vector<size_t> out = {0};
  for (size_t i = 1; i < trials.size(); ++i) {
    if (!(trials[i].cost < options_.ambiguity_ratio * trials[0].cost)) break;
    bool is_new = true;
    for (const Pose4& T : counted)
      is_new = is_new && Distinct(trials[i].T, T, V_window, yaw_counts);
    if (!is_new) continue;
    out.push_back(i);
    count(trials[i].T);
  }
  return out;
}

std::optional<InitResult> AlignmentInitializer::TryAlignment(
    DroneId drone, Time t, const Window& window, const SlidingWindowGraph& graph,
    const DroneStates& drones, const std::vector<CandidateSighting>& sightings) {
  auto last = last_attempt_.find(drone);
  if (last != last_attempt_.end() && t - last->second < options_.retry_interval_s) {
    return std::nullopt;
  }
  Constraints c = Gather(drone, window, graph, drones);
  const auto& io = options_;
  const bool enough_ranges =
      c.n_ranges >= io.min_ranges && c.motion_self + c.motion_drone >= io.min_motion_m;
  const bool enough_dets =
      c.n_dets >= io.min_detections && (c.n_dets + c.n_ranges) >= io.min_detections + 2;
  const std::vector<size_t> usable = Usable(drone, sightings, drones);
  const bool enough_sightings = static_cast<int>(usable.size()) >= io.min_sightings;
  if (!enough_ranges && !enough_dets && !enough_sightings) return std::nullopt;
  last_attempt_[drone] = t;

  GatherSightings(drone, sightings, usable, &c);
  std::optional<Pose4> with_sightings;
  if (c.costs.size() > c.first_sighting) {
    Pose4 best;
    if (auto r = Accept(drone, c, window, sightings, usable, &best)) return r;
    if (!enough_ranges && !enough_dets) return std::nullopt;
    // The sightings do not back it: the ranges and detections alone decide,
    // as without sightings.
    with_sightings = best;
    c.costs.resize(c.first_sighting);
    c.sighting_index.clear();
    c.sighting_starts.clear();
  }
  std::optional<InitResult> r = Accept(drone, c, window, sightings, usable);
  // But not against the sightings' own best fit: clutter can keep the right
  // one under the inlier share while the ranges alone pick a mirror.
  if (r && with_sightings) {
    const std::vector<Pose4> V_window = WindowVio(drone, window);
    if (Distinct(r->alignment, *with_sightings, V_window,
                 PositionSpan(V_window) >= io.yaw_free_below_m)) {
      return std::nullopt;
    }
  }
  return r;
}

std::optional<InitResult> AlignmentInitializer::Accept(
    DroneId drone, const Constraints& c, const Window& window,
    const std::vector<CandidateSighting>& sightings, const std::vector<size_t>& usable,
    Pose4* best) {
  const auto& io = options_;
  const std::vector<Trial> trials = RunTrials(drone, c, window);
  if (best) *best = trials.front().T;
  int residuals = 0;
  for (size_t i = 0; i < c.first_sighting; ++i) residuals += c.costs[i]->num_residuals();
  if (KnownZ(drone)) ++residuals;  // the height prior
  double cost = trials.front().base_cost;
  std::vector<size_t> explained;
  const size_t n_sightings = c.costs.size() - c.first_sighting;
  if (n_sightings > 0) {
    // The sightings the best trial explains count like detections; most of
    // them must be explained.
    double inlier_cost = 0.0;
    std::tie(explained, inlier_cost) = SightingInliers(drone, c, trials.front().T, sightings);
    if (explained.size() < io.min_sighting_inlier_share * n_sightings) return std::nullopt;
    // Sightings of a drone that has not moved leave its yaw free (only its
    // own sightings of k see it): a guess would be installed as an estimate.
    const auto by_drone = std::count_if(explained.begin(), explained.end(),
                                        [&](size_t k) { return sightings[k].observer == drone; });
    if (PositionSpan(WindowVio(drone, window)) < io.yaw_free_below_m &&
        by_drone < io.min_detections) {
      return std::nullopt;
    }
    cost += inlier_cost;
    residuals += 3 * static_cast<int>(explained.size());
  }
  const double normalized = 2.0 * cost / std::max(1, residuals);
  if (normalized > io.max_normalized_cost) return std::nullopt;
  if (Hypotheses(drone, trials, window).size() > 1) return std::nullopt;  // ambiguous
  // Every sighting the alignment explains, not only the subsample tried.
  if (!explained.empty())
    explained = ExplainedSightings(drone, trials.front().T, sightings, usable);
  return InitResult{trials.front().T, normalized, std::move(explained)};
}

std::vector<Pose4> AlignmentInitializer::CandidateAlignments(
    DroneId drone, const Window& window, const SlidingWindowGraph& graph, const DroneStates& drones,
    const std::vector<CandidateSighting>& sightings, size_t max_n) {
  Constraints c = Gather(drone, window, graph, drones);
  if (!c.ref) return {};
  std::vector<size_t> by_self;
  for (size_t k = 0; k < sightings.size(); ++k) {
    if (sightings[k].observer == self_ && Connects(sightings[k], drone)) by_self.push_back(k);
  }
  GatherSightings(drone, sightings, by_self, &c);
  if (c.costs.empty()) return {};
  const std::vector<Trial> trials = RunTrials(drone, c, window, options_.joint_translation_trials);
  const std::vector<Pose4> V_window = WindowVio(drone, window);
  std::vector<Pose4> out;
  for (const Trial& trial : trials) {
    if (out.size() >= max_n) break;
    // Distinct in yaw even where the drone's own motion cannot show it: the
    // other drone's sightings and ranges may.
    bool is_new = true;
    for (const Pose4& T : out) is_new = is_new && Distinct(trial.T, T, V_window, true);
    if (is_new) out.push_back(trial.T);
  }
  return out;
}

bool AlignmentInitializer::DistinctPlacements(DroneId drone, const Pose4& a, const Pose4& b,
                                              const Window& window) const {
  const std::vector<Pose4> V_window = WindowVio(drone, window);
  return Distinct(a, b, V_window, PositionSpan(V_window) >= options_.yaw_free_below_m);
}

bool AlignmentInitializer::YawObservable(DroneId drone, const Window& window) const {
  return PositionSpan(WindowVio(drone, window)) >= options_.yaw_free_below_m;
}

double AlignmentInitializer::MeanZ(DroneId d, const Window& window,
                                   const SlidingWindowGraph& graph) {
  double sum = 0;
  int n = 0;
  for (const auto& kf : window) {
    const auto v = kf.var.find(d);
    if (v == kf.var.end() || !graph.HasVariable(v->second)) continue;
    sum += graph.Value(v->second).p().z();
    ++n;
  }
  return n ? sum / n : std::nan("");
}

double AlignmentInitializer::MirrorDistance(DroneId d, const Window& window,
                                            const SlidingWindowGraph& graph) const {
  double worst = 0;
  for (const auto& kf : window) {
    const auto v = kf.var.find(d), k = kf.var.find(self_);
    if (v == kf.var.end() || k == kf.var.end() || !graph.HasVariable(v->second) ||
        !graph.HasVariable(k->second)) {
      continue;
    }
    worst =
        std::max(worst, std::abs(graph.Value(v->second).p().z() - graph.Value(k->second).p().z()));
  }
  return 2 * worst;
}

std::optional<MirrorTest> AlignmentInitializer::TestMirror(
    DroneId drone, const Pose4& T, const Window& window, const SlidingWindowGraph& graph,
    const DroneStates& drones, const std::set<DroneId>& unresolved) const {
  // The mirror: every drone whose side is unresolved reflected through k's
  // mean height, as a z offset of its alignment. With all of them in
  // horizontal planes, it keeps every range among them and to k; vertical
  // VIO motion, detections and height references break it.
  const double plane = MeanZ(self_, window, graph);
  std::map<DroneId, double> shift;
  for (DroneId d : unresolved) {
    const double z = MeanZ(d, window, graph);
    // A drone with a height reference keeps its side: its prior is not in
    // this test, so reflecting it would go unpunished.
    if (d != self_ && d != drone && std::isfinite(z) && !KnownZ(d)) shift[d] = 2.0 * (plane - z);
  }
  const double z = MeanZ(drone, window, graph);
  if (!std::isfinite(plane) || !std::isfinite(z)) return std::nullopt;
  const Constraints here_c = Gather(drone, window, graph, drones);
  if (here_c.costs.empty()) return std::nullopt;
  // With no other drone reflected (two drones), the mirror's costs are these.
  const Constraints shifted_c =
      shift.empty() ? Constraints{} : Gather(drone, window, graph, drones, shift);
  const Constraints& mirror_c = shift.empty() ? here_c : shifted_c;
  // Each side is fitted held to its half-space of T.z: a free refit from the
  // mirror image would slide back to T wherever the cost has one minimum.
  const std::unique_ptr<ceres::CostFunction> prior = HeightPrior(drone);
  const Eigen::Vector3d& p = T.p();
  const double T_plane = p.z() + (plane - z);  // puts the drone at k's mean height
  const bool below = z < plane;
  const Trial here =
      SolveTrial(here_c, {p.x(), p.y(), p.z(), T.yaw()}, prior.get(), ZBound{T_plane, below});
  const Trial mirror = SolveTrial(mirror_c, {p.x(), p.y(), 2.0 * T_plane - p.z(), T.yaw()},
                                  prior.get(), ZBound{T_plane, !below});
  return MirrorTest{here.T,
                    mirror.T,
                    mirror.base_cost - here.base_cost,
                    std::move(shift),
                    MirrorDistance(drone, window, graph),
                    prior != nullptr};
}

}  // namespace swarmfuse
