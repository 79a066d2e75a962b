#include "estimator/swarm_estimator.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace swarmfuse {
namespace {

constexpr Time kMaxTime = std::numeric_limits<double>::max();
// The innovation test of a VIO step waits for this many measurements after
// it (at 50 Hz per pair, a few frames), or at most this long.
constexpr int kMinJumpRows = 10;
constexpr double kMaxJumpWaitS = 0.5;

}  // namespace

void ApplyLogMeta(const LogMeta& meta, EstimatorOptions* options) {
  options->factors.antennas = meta.antennas;
  options->factors.range_calibration = meta.range_calibration;
  if (std::isfinite(meta.noise.uwb_std_m) && meta.noise.uwb_std_m > 0) {
    options->factors.uwb_sigma_m = meta.noise.uwb_std_m;
  }
}

SwarmEstimator::SwarmEstimator(EstimatorOptions options)
    : options_(std::move(options)),
      drones_(options_.self),
      frames_(options_.self, options_.frames),
      policy_(options_.self, options_.keyframes, options_.pruning),
      association_(options_.association),
      factors_(options_.self, options_.factors, options_.pruning.range_policy, graph_, window_,
               drones_, frames_),
      initializer_(options_.self, options_.init,
                   {options_.factors.use_uwb, options_.factors.use_detections}),
      joint_(options_.init),
      health_(options_.health, {options_.factors.use_uwb, options_.factors.use_detections}),
      telemetry_(options_.self, options_.pruning.enabled) {}

SwarmEstimator::~SwarmEstimator() = default;

KeyframeId SwarmEstimator::NewestKeyframeId() const {
  return window_.empty() ? -1 : window_.back().id;
}

std::pair<Time, Time> SwarmEstimator::WindowTimes() const {
  if (window_.empty()) return {0.0, 0.0};
  return {window_.front().t, window_.back().t};
}

std::vector<DetectionLabel> SwarmEstimator::TakeDetectionLabels() {
  std::vector<DetectionLabel> labels = association_.TakeLabels();
  for (DetectionLabel& l : labels) l.estimator = options_.self;
  return labels;
}

void SwarmEstimator::OnMessage(const BroadcastMessage& msg) {
  frames_.OnMessage(msg);
  if (msg.sender != options_.self) arrivals_.emplace_back(msg.sender, msg.t);
}

void SwarmEstimator::Advance(Time now, std::vector<RelativeEstimate>* solves) {
  now_ = now;
  Publish(now);
  for (const auto& [sender, stamp] : arrivals_) health_.OnArrival(sender, stamp, now);
  arrivals_.clear();
  for (auto& e : health_.CheckClocks(now)) telemetry_.RecordHealth(std::move(e));
  while (const auto tf = frames_.NextDue(now)) ProcessFrame(*tf, solves);
}

void SwarmEstimator::ProcessFrame(Time tf, std::vector<RelativeEstimate>* solves) {
  CheckJumps(tf);
  std::optional<Frame> frame = frames_.Build(tf);
  if (!frame) return;
  if (!options_.factors.use_detections) frame->detections.clear();
  std::vector<Detection> unresolved;
  std::vector<Detection> resolved =
      association_.Resolve(frame->detections, frame->vio, drones_, &unresolved);
  QueueOutgoing(frame->detections, resolved);
  frame->detections = std::move(resolved);
  KeepSightings(*frame, unresolved);
  factors_.Collect(*frame);
  KeepRecent(*frame);
  CheckStreams(tf);
  if (!policy_.IsKeyframe(window_, tf, frame->vio, frame->detections)) return;
  std::map<DroneId, VioSample> vio = frame->vio;
  const auto [ranges, detections] = factors_.TakeForKeyframe(std::move(*frame));
  AddKeyframe(tf, std::move(vio), ranges, detections);

  bool unplaced = false;
  for (DroneId d : seen_) unplaced = unplaced || !IsInitialized(d);
  if (unplaced) {
    ForgetPlacedSightings();
    // Once per keyframe, not per drone tried: a median over each drone's window.
    initializer_.SetMeasuredFloors(factors_.heights().Floors());
  }
  for (DroneId d : seen_) {
    if (!IsInitialized(d)) TryInitialize(d, tf);
  }
  if (unplaced) TryJointInitialize(tf);
  while (static_cast<int>(window_.size()) > options_.keyframes.window_size) Marginalize();

  if (!drones_.AnyInitialized()) return;
  const SolveReport r = SolveNow();
  CheckHealth();
  RefreshAlignments();
  TestMirrors(tf);
  HoldBack(r);
  EmitSolve(window_.back(), solves);
}

void SwarmEstimator::HoldBack(const SolveReport& r) {
  if (!(options_.compute_slowdown > 0)) return;
  std::map<DroneId, Pose4> alignments;
  for (const auto& [d, st] : drones_.all()) {
    if (st.initialized) alignments[d] = st.alignment;
  }
  pending_.emplace_back(now_ + options_.compute_slowdown * 1e-3 * r.total_ms,
                        std::move(alignments));
}

void SwarmEstimator::Publish(Time now) {
  while (!pending_.empty() && pending_.front().first <= now) {
    published_ = std::move(pending_.front().second);
    pending_.pop_front();
  }
}

void SwarmEstimator::AssignVariables(Keyframe& kf) {
  std::optional<Eigen::Vector3d> self_p;
  if (auto it = kf.vio.find(options_.self); it != kf.vio.end()) self_p = it->second.p;
  for (const auto& [d, s] : kf.vio) {
    seen_.insert(d);
    const std::optional<VariableKey> prev = window_.NewestVariable(d);
    const bool hover = prev && policy_.Hovers(d, window_.anchor(*prev), s, self_p);
    kf.hover[d] = hover;
    if (d != options_.self) {
      ++kf.unpruned.variables;
      if (prev) ++kf.unpruned.residuals;  // its VIO motion factor
    }
    if (hover) {
      kf.var[d] = *prev;
      continue;
    }
    const VariableKey key{d, kf.id};
    window_.anchors()[key] = VariableAnchor{s, self_p};
    kf.var[d] = key;
    if (d == options_.self) {
      graph_.AddVariable(key, ToPose4(s), /*constant=*/true);
    } else if (IsInitialized(d)) {
      graph_.AddVariable(key, *drones_.Alignment(d) * ToPose4(s));
    }
  }
}

void SwarmEstimator::AddKeyframe(Time tf, std::map<DroneId, VioSample> vio,
                                 const std::vector<UwbRange>& ranges,
                                 const std::vector<Detection>& detections) {
  Keyframe kf;
  kf.id = next_keyframe_id_++;
  kf.t = tf;
  kf.vio = std::move(vio);
  AssignVariables(kf);
  factors_.MoveOnto(kf, ranges, detections);
  window_.keyframes().push_back(std::move(kf));
  factors_.AddFactors(window_.back(), /*gate=*/true);
}

void SwarmEstimator::InstallDrone(DroneId drone, const Pose4& alignment) {
  DroneState& st = drones_[drone];
  st.initialized = true;
  st.alignment = alignment;
  st.reinit_pending = false;
  st.mirror = {};
  health_.Reset(drone);
  for (const auto& [key, anchor] : window_.anchors()) {
    if (key.drone == drone && !graph_.HasVariable(key)) {
      graph_.AddVariable(key, alignment * ToPose4(anchor.vio));
    }
  }
  // Gated against the new alignment: an outlier of the window (e.g. a false
  // positive detection) must not enter unchecked, where the health check's
  // mean of raw squared residuals would see it and uninstall the drone again.
  for (auto& kf : window_.keyframes()) factors_.AddFactors(kf, /*gate=*/true);
}

void SwarmEstimator::UninstallDrone(DroneId drone) {
  drones_[drone].initialized = false;
  drones_[drone].reinit_pending = true;  // the next initialization is a re-init
  for (const auto& [key, anchor] : window_.anchors()) {
    if (key.drone == drone && graph_.HasVariable(key)) graph_.RemoveVariable(key);
  }
  // Refused against the old estimate: gate them again against the next.
  for (auto& kf : window_.keyframes()) FactorBuilder::ClearRefusals(kf, drone);
}

void SwarmEstimator::CheckHealth() {
  for (DroneId d : health_.LostDrones(window_, graph_, drones_)) {
    for (auto& kf : window_.keyframes()) {
      FactorBuilder::ClearRefusals(kf, d);
      factors_.AddFactors(kf, /*gate=*/false);
    }
  }
  for (auto& [d, st] : drones_.all()) {
    if (!st.initialized) continue;
    // Raw errors, not robustified: a wrong alignment shows in all of them.
    if (health_.Diverged(d, factors_.RawErrors(d))) UninstallDrone(d);
  }
}

void SwarmEstimator::CheckStreams(Time now) {
  for (DroneId d : seen_) {
    if (d == options_.self) continue;
    const std::optional<Time> latest = frames_.LatestVio(d);
    if (!latest) continue;
    if (auto e = health_.CheckStream(d, *latest, now)) telemetry_.RecordHealth(std::move(*e));
  }
}

void SwarmEstimator::KeepRecent(const Frame& frame) {
  if (health_.options().jump_false_alarm <= 0) return;
  recent_ranges_.insert(recent_ranges_.end(), frame.ranges.begin(), frame.ranges.end());
  recent_detections_.insert(recent_detections_.end(), frame.detections.begin(),
                            frame.detections.end());
  const Time oldest = frame.t - options_.frames.vio_history_s;
  while (!recent_ranges_.empty() && recent_ranges_.front().t < oldest) recent_ranges_.pop_front();
  while (!recent_detections_.empty() && recent_detections_.front().t < oldest) {
    recent_detections_.pop_front();
  }
}

void SwarmEstimator::CheckJumps(Time now) {
  const HealthOptions& h = health_.options();
  if (h.jump_false_alarm <= 0) return;
  std::vector<DroneId> drones{options_.self};
  for (const auto& [d, st] : drones_.all()) {
    if (st.initialized) drones.push_back(d);
  }
  for (DroneId d : drones) {
    // A step in the VIO stream is a candidate; the innovation test of the
    // measurements after it says whether the VIO or the motion is wrong.
    auto it = examined_until_.find(d);
    const Time after = it == examined_until_.end() ? -kMaxTime : it->second;
    const auto j = frames_.LocateJump(d, after, h.jump_min_step_m, h.jump_min_step_yaw_rad);
    if (!j) continue;
    const Innovation in = health_.TestInnovation(
        factors_.InnovationRows(recent_ranges_, recent_detections_, d, j->t));
    if (in.rows < kMinJumpRows && now - j->t < kMaxJumpWaitS) continue;  // wait for more
    examined_until_[d] = j->t;
    if (!in.significant) continue;
    RepairJump(d, *j);
    telemetry_.RecordHealth(HealthEvent{
        now, options_.self, d, "vio_jump", in.shift.norm(),
        fmt::format("VIO jump of drone {} at t = {:.2f} s ({:.2f} m, {:.1f}°; the measurements "
                    "after it called for a {:.2f} m shift, χ² {:.0f}): re-aligned after it",
                    d, j->t, j->step_m, j->step_yaw_rad * 180.0 / M_PI, in.shift.norm(), in.chi2)});
  }
}

void SwarmEstimator::RepairJump(DroneId d, const VioJump& jump) {
  const Pose4 C = jump.J.Inverse();  // undoes the jump
  const bool self = d == options_.self;
  frames_.CorrectVio(d, jump.t, C);
  // d's alignment before the jump, from its newest variable anchored there.
  Pose4 T = *drones_.Alignment(d);
  Keyframe* cut = nullptr;  // the first keyframe after the jump
  for (auto& kf : window_.keyframes()) {
    auto it = kf.vio.find(d);
    if (it == kf.vio.end()) continue;
    if (it->second.t < jump.t) {
      const VariableKey key = kf.var.at(d);
      if (!self && graph_.HasVariable(key)) {
        T = graph_.Value(key) * ToPose4(window_.anchor(key).vio).Inverse();
      }
      continue;
    }
    it->second = TransformedVio(it->second, C);
    if (!cut) cut = &kf;
  }
  for (auto& [key, anchor] : window_.anchors()) {
    if (key.drone == d && anchor.vio.t >= jump.t) anchor.vio = TransformedVio(anchor.vio, C);
    if (self && anchor.self_p && anchor.vio.t >= jump.t)
      *anchor.self_p = C.TransformFrom(*anchor.self_p);
  }
  if (!cut) return;
  // The cut keyframe's measurements of d straddle the jump (moved onto it
  // through the jumped VIO): dropped, with its variable's factors.
  const VariableKey cut_key = cut->var.at(d);
  auto& rs = cut->ranges;
  rs.erase(std::remove_if(rs.begin(), rs.end(),
                          [d](const RangeObservation& m) { return m.i == d || m.j == d; }),
           rs.end());
  auto& ds = cut->detections;
  ds.erase(std::remove_if(
               ds.begin(), ds.end(),
               [d](const DetectionObservation& m) { return m.observer == d || m.target == d; }),
           ds.end());
  if (graph_.HasVariable(cut_key)) graph_.RemoveVariable(cut_key);
  graph_.AddVariable(cut_key, T * ToPose4(window_.anchor(cut_key).vio), /*constant=*/self);
  for (auto& kf : window_.keyframes()) {
    const auto v = kf.var.find(d);
    if (v != kf.var.end() && kf.id > cut->id && graph_.HasVariable(v->second)) {
      graph_.SetValue(v->second, T * ToPose4(window_.anchor(v->second).vio));
    }
  }
  if (!self) drones_[d].alignment = T;
  health_.Reset(d);
  for (auto& kf : window_.keyframes()) {
    FactorBuilder::ClearRefusals(kf, d);
    factors_.AddFactors(kf, /*gate=*/true);
  }
}

void SwarmEstimator::RefreshAlignments() {
  for (auto& [d, st] : drones_.all()) {
    if (!st.initialized) continue;
    for (auto it = window_.keyframes().rbegin(); it != window_.keyframes().rend(); ++it) {
      auto v = it->var.find(d);
      if (v == it->var.end() || !graph_.HasVariable(v->second)) continue;
      st.alignment = graph_.Value(v->second) * ToPose4(window_.anchor(v->second).vio).Inverse();
      break;
    }
  }
}

void SwarmEstimator::TestMirrors(Time t) {
  const InitializationOptions& io = options_.init;
  if (io.mirror_check_interval_s < 0) return;
  std::set<DroneId> unresolved;
  for (const auto& [d, st] : drones_.all()) {
    if (st.initialized && !st.mirror.resolved) unresolved.insert(d);
  }
  for (auto& [d, st] : drones_.all()) {
    if (!unresolved.count(d) || t - st.mirror.tested_at < io.mirror_check_interval_s) continue;
    st.mirror.tested_at = t;
    const auto test =
        initializer_.TestMirror(d, st.alignment, window_, graph_, drones_, unresolved);
    st.mirror.resolved = test && test->cost_gap > io.mirror_min_cost_gap;
    if (test) st.mirror.distance_m = test->mirror_distance_m;
    if (test && io.mirror_flip && !test->height_referenced &&
        test->cost_gap < -io.mirror_min_cost_gap) {
      FlipToMirror(t, d, *test);
      return;  // the others' alignments changed: test them at the next frame
    }
  }
}

void SwarmEstimator::FlipToMirror(Time t, DroneId d, const MirrorTest& test) {
  std::map<DroneId, Pose4> to{{d, test.mirror}};
  for (const auto& [j, dz] : test.partner_z_shift) {
    const Pose4 T = *drones_.Alignment(j);
    to[j] = Pose4(T.p() + Eigen::Vector3d(0, 0, dz), T.yaw());
  }
  // Out first, then in: each is installed against the others' new values.
  for (const auto& [j, T] : to) UninstallDrone(j);
  for (const auto& [j, T] : to) InstallDrone(j, T);
  telemetry_.RecordHealth(HealthEvent{
      t, options_.self, d, "z_mirror_flip", test.mirror.p().z() - test.here.p().z(),
      fmt::format("drone {}'s mirror image fits the window better (cost {:.1f} lower): drone {} "
                  "moved {:+.2f} m in z{}",
                  d, -test.cost_gap, d, test.mirror.p().z() - test.here.p().z(),
                  to.size() > 1 ? fmt::format(", with {} other(s)", to.size() - 1) : "")});
}

bool SwarmEstimator::ZAmbiguous(DroneId d) const {
  if (options_.init.mirror_check_interval_s < 0) return false;
  const auto it = drones_.all().find(d);
  return it != drones_.all().end() && !it->second.mirror.resolved &&
         !(it->second.mirror.distance_m < options_.init.mirror_min_separation_m);
}

void SwarmEstimator::EmitSolve(const Keyframe& kf, std::vector<RelativeEstimate>* out) {
  if (!out) return;
  const size_t first = out->size();
  const Pose4 P_self = ToPose4(kf.vio.at(options_.self));
  for (const auto& [d, s] : kf.vio) {
    if (d == options_.self || !IsInitialized(d)) continue;
    RelativeEstimate e;
    e.t = kf.t;
    e.observer = options_.self;
    e.target = d;
    e.pose = Between(P_self, *drones_.Alignment(d) * ToPose4(s));
    e.kind = RelativeEstimate::Kind::kSolve;
    e.z_ambiguous = ZAmbiguous(d);
    out->push_back(e);
  }
  if (options_.output_covariance) AddCovariances(kf, out, first);
}

// e = between(P_self, X·Δ), with X drone d's newest variable and Δ =
// V(anchor)⁻¹·V(now) (non-zero while X spans a hover): P_self is constant
// (the gauge), so Σ_e = H J Σ_X Jᵀ Hᵀ, with H = ∂between/∂b and J = ∂(X·Δ)/∂X
// = [I, R'(ψ_X)Δp; 0, 1].
void SwarmEstimator::AddCovariances(const Keyframe& kf, std::vector<RelativeEstimate>* out,
                                    size_t first) {
  std::vector<VariableKey> keys;
  for (size_t i = first; i < out->size(); ++i) {
    const auto v = kf.var.find((*out)[i].target);
    if (v == kf.var.end() || !graph_.HasVariable(v->second)) return;
    keys.push_back(v->second);
  }
  const std::map<VariableKey, Matrix4> cov = graph_.MarginalCovariances(keys);
  if (cov.empty()) return;
  const Pose4 P_self = ToPose4(kf.vio.at(options_.self));
  for (size_t i = first; i < out->size(); ++i) {
    RelativeEstimate& e = (*out)[i];
    const VariableKey& key = keys[i - first];
    const Pose4 X = graph_.Value(key);
    const Pose4 delta = ToPose4(window_.anchor(key).vio).Inverse() * ToPose4(kf.vio.at(e.target));
    Matrix4 J = Matrix4::Identity();
    const double c = std::cos(X.yaw()), s = std::sin(X.yaw());
    J(0, 3) = -s * delta.p().x() - c * delta.p().y();
    J(1, 3) = c * delta.p().x() - s * delta.p().y();
    Matrix4 H;
    Between(P_self, X * delta, nullptr, &H);
    const Matrix4 A = H * J;
    e.covariance = A * cov.at(key) * A.transpose();
  }
}

void SwarmEstimator::Predict(Time now, std::vector<RelativeEstimate>* out) const {
  const double ext = options_.frames.max_prediction_extrapolation_s;
  const auto s_self = frames_.VioAt(options_.self, now, ext);
  if (!s_self) return;
  const Pose4 P_self = ToPose4(*s_self);
  const bool held = options_.compute_slowdown > 0;
  for (const auto& [d, st] : drones_.all()) {
    // With a modelled compute latency, the alignments of the last solve
    // that has finished on the modelled board.
    const Pose4* T = st.initialized ? &st.alignment : nullptr;
    if (held) {
      const auto pub = published_.find(d);
      T = pub == published_.end() ? nullptr : &pub->second;
    }
    if (!T) continue;
    const auto s = frames_.VioAt(d, now, ext);
    if (!s) continue;
    RelativeEstimate e;
    e.t = now;
    e.observer = options_.self;
    e.target = d;
    e.pose = Between(P_self, *T * ToPose4(*s));
    e.kind = RelativeEstimate::Kind::kPrediction;
    e.z_ambiguous = ZAmbiguous(d);
    out->push_back(e);
  }
}

SolveReport SwarmEstimator::SolveNow() {
  const SolveReport r = graph_.Solve(options_.solver);
  telemetry_.RecordSolve(r, window_);
  return r;
}

void SwarmEstimator::SetFreeValues(const std::map<VariableKey, Pose4>& values) {
  for (const auto& [key, value] : values) {
    if (graph_.IsConstant(key)) {
      throw std::invalid_argument("SetFreeValues: " + key.ToString() + " is held constant");
    }
    graph_.SetValue(key, value);
  }
}

SolveReport SwarmEstimator::SolveWith(const SolverOptions& options) {
  return graph_.Solve(options);
}

void SwarmEstimator::Marginalize() {
  const Keyframe& oldest = window_.front();
  std::vector<VariableKey> removed_free, removed_const;
  for (const auto& [d, key] : oldest.var) {
    if (window_.References(key) > 1) continue;  // merged into a later keyframe: it stays
    if (!graph_.HasVariable(key)) continue;
    (graph_.IsConstant(key) ? removed_const : removed_free).push_back(key);
  }
  std::vector<VariableKey> removed = removed_free;
  removed.insert(removed.end(), removed_const.begin(), removed_const.end());
  std::vector<marginalization::FactorView> views;
  if (options_.marginalization.strategy != marginalization::MarginalizationStrategy::kDrop &&
      !removed_free.empty()) {
    views = graph_.ViewsOfFactorsTouching(removed);
  }
  graph_.Apply(views.empty()
                   ? marginalization::Removal(removed)
                   : marginalization::Marginalize(views, removed, options_.marginalization));
  for (const auto& [d, key] : oldest.var) {
    if (window_.References(key) == 1) window_.anchors().erase(key);
  }
  window_.keyframes().pop_front();
}

}  // namespace swarmfuse
