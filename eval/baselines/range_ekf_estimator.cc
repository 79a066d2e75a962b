#include "eval/baselines/range_ekf_estimator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

namespace swarmfuse::baselines {
namespace {

constexpr double kMinRange = 1e-4;  // m; the firmware's guard against 0/0

enum Input { kVxi = 0, kVyi, kRi, kVxj, kVyj, kRj };

}  // namespace

RelativeState RelativeMotion(const RelativeState& x, const RelativeInputs& u, Eigen::Matrix3d* A,
                             InputJacobian* B) {
  const double c = std::cos(x[2]), s = std::sin(x[2]);
  const double vxj = u[kVxj], vyj = u[kVyj], ri = u[kRi];
  RelativeState f;
  f[0] = c * vxj - s * vyj - u[kVxi] + ri * x[1];
  f[1] = s * vxj + c * vyj - u[kVyi] - ri * x[0];
  f[2] = u[kRj] - ri;
  if (A) {
    *A << 0.0, ri, -s * vxj - c * vyj,  //
        -ri, 0.0, c * vxj - s * vyj,    //
        0.0, 0.0, 0.0;
  }
  if (B) {
    *B << -1.0, 0.0, x[1], c, -s, 0.0,  //
        0.0, -1.0, -x[0], s, c, 0.0,    //
        0.0, 0.0, -1.0, 0.0, 0.0, 1.0;
  }
  return f;
}

RelativeState PropagateRelativeState(const RelativeState& x, const RelativeInputs& u, double dt,
                                     Eigen::Matrix3d* F, InputJacobian* G) {
  Eigen::Matrix3d A;
  InputJacobian B;
  RelativeState next = x + RelativeMotion(x, u, F ? &A : nullptr, G ? &B : nullptr) * dt;
  next[2] = WrapAngle(next[2]);
  if (F) *F = Eigen::Matrix3d::Identity() + A * dt;
  if (G) *G = B * dt;
  return next;
}

Eigen::Matrix3d ProcessNoise(const RelativeState& x, const RelativeInputs& u, double dt,
                             const EkfOptions& options) {
  InputJacobian B;
  RelativeMotion(x, u, nullptr, &B);
  RelativeInputs psd;
  psd << options.velocity_psd, options.velocity_psd, options.yaw_rate_psd, options.velocity_psd,
      options.velocity_psd, options.yaw_rate_psd;
  return B * psd.asDiagonal() * B.transpose() * dt;
}

double PredictRange(const RelativeState& x, double dz, Eigen::RowVector3d* H) {
  const double d = std::max(std::sqrt(x[0] * x[0] + x[1] * x[1] + dz * dz), kMinRange);
  if (H) *H << x[0] / d, x[1] / d, 0.0;
  return d;
}

RangeEkfEstimator::RangeEkfEstimator(DroneId self, const EkfOptions& options,
                                     std::map<DroneId, double> height_offsets)
    : self_(self), options_(options), height_offsets_(std::move(height_offsets)) {}

void RangeEkfEstimator::OnMessage(const BroadcastMessage& msg) {
  if (const auto* vio = std::get_if<VioSample>(&msg.payload)) {
    AddVio(*vio);
  } else if (const auto* range = std::get_if<UwbRange>(&msg.payload)) {
    // Only this drone's own links: the paper's filter has no use for others'.
    if ((range->from == self_) != (range->to == self_)) pending_ranges_.push_back(*range);
  }
  // Detections are not part of this baseline.
}

void RangeEkfEstimator::AddVio(const VioSample& s) {
  std::deque<InputSample>& samples = inputs_[s.drone];
  InputSample in;
  in.t = s.t;
  in.yaw = YawFromQuaternion(s.q);
  const Eigen::Vector3d v_body = YawRotation(in.yaw).transpose() * s.v;
  in.vx = v_body.x();
  in.vy = v_body.y();
  in.z = s.p.z();
  in.vz = s.v.z();
  if (!samples.empty()) {
    InputSample& prev = samples.back();
    if (s.t <= prev.t) return;  // late or duplicate: the history is time ordered
    // The yaw rate over [prev, this] belongs to prev's segment; the newest
    // sample keeps using it until the next one arrives.
    prev.yaw_rate = WrapAngle(in.yaw - prev.yaw) / (s.t - prev.t);
    in.yaw_rate = prev.yaw_rate;
  }
  samples.push_back(in);
  while (samples.size() > 2 && samples.front().t < s.t - options_.input_history_s) {
    samples.pop_front();
  }
}

RangeEkfEstimator::InputSegment RangeEkfEstimator::InputAt(DroneId drone, Time t) const {
  InputSegment seg;
  auto it = inputs_.find(drone);
  if (it == inputs_.end() || it->second.empty()) return seg;
  const std::deque<InputSample>& d = it->second;
  auto after =
      std::upper_bound(d.begin(), d.end(), t, [](Time x, const InputSample& s) { return x < s.t; });
  if (after == d.begin()) {  // before the first sample: hold it
    seg.vx = d.front().vx;
    seg.vy = d.front().vy;
    seg.r = d.front().yaw_rate;
    seg.next_t = d.front().t;
    return seg;
  }
  const InputSample& a = *(after - 1);
  seg.r = a.yaw_rate;
  if (after == d.end()) {
    seg.vx = a.vx;
    seg.vy = a.vy;
  } else {
    // Mean of the two ends: second order for smoothly varying velocity.
    seg.vx = 0.5 * (a.vx + after->vx);
    seg.vy = 0.5 * (a.vy + after->vy);
    seg.next_t = after->t;
  }
  return seg;
}

double RangeEkfEstimator::HeightAt(DroneId drone, Time t) const {
  const std::deque<InputSample>& d = inputs_.at(drone);
  auto offset = height_offsets_.find(drone);
  const double o = offset == height_offsets_.end() ? 0.0 : offset->second;
  auto after =
      std::upper_bound(d.begin(), d.end(), t, [](Time x, const InputSample& s) { return x < s.t; });
  if (after == d.begin()) return d.front().z + o;
  const InputSample& a = *(after - 1);
  if (after == d.end()) return a.z + a.vz * std::min(t - a.t, options_.max_input_hold_s) + o;
  const double w = (t - a.t) / (after->t - a.t);
  return (1.0 - w) * a.z + w * after->z + o;
}

Time RangeEkfEstimator::PropagationLimit(DroneId target) const {
  return std::min(inputs_.at(self_).back().t, inputs_.at(target).back().t) +
         options_.max_input_hold_s;
}

void RangeEkfEstimator::Propagate(DroneId target, Time t_end, Filter* f) const {
  t_end = std::min(t_end, PropagationLimit(target));
  while (f->t < t_end) {
    const InputSegment si = InputAt(self_, f->t);
    const InputSegment sj = InputAt(target, f->t);
    const Time next = std::min({t_end, f->t + options_.max_step_s, si.next_t, sj.next_t});
    const double dt = next - f->t;
    if (!(dt > 0.0)) break;
    RelativeInputs u;
    u << si.vx, si.vy, si.r, sj.vx, sj.vy, sj.r;
    Eigen::Matrix3d F;
    const Eigen::Matrix3d Q = ProcessNoise(f->x, u, dt, options_);
    f->x = PropagateRelativeState(f->x, u, dt, &F);
    f->P = F * f->P * F.transpose() + Q;
    f->t = next;
  }
}

void RangeEkfEstimator::Reset(Filter* f, Time t, double r, double sigma, double dz) const {
  f->t = t;
  f->consecutive_rejections = 0;
  f->has_update = false;
  const double yaw = WrapAngle(options_.initial_yaw_rad);
  const double sy2 = options_.initial_yaw_std_rad * options_.initial_yaw_std_rad;
  if (options_.init == EkfOptions::Init::kFixed) {
    f->x << options_.initial_x_m, options_.initial_y_m, yaw;
    const double sp2 = options_.initial_position_std_m * options_.initial_position_std_m;
    f->P = Eigen::Vector3d(sp2, sp2, sy2).asDiagonal();
    return;
  }
  const double rho = std::sqrt(std::max(r * r - dz * dz, 0.0));
  const Eigen::Vector2d radial(std::cos(options_.initial_bearing_rad),
                               std::sin(options_.initial_bearing_rad));
  f->x << rho * radial, yaw;
  // Radially the range pins it down; tangentially it may be anywhere on the
  // circle, whose points lie within ~ρ of each other per axis.
  const double tangential = std::max(rho, sigma);
  const Eigen::Matrix2d E =
      (Eigen::Matrix2d() << radial, Eigen::Vector2d(-radial.y(), radial.x())).finished();
  f->P.setZero();
  f->P.topLeftCorner<2, 2>() =
      E * Eigen::Vector2d(sigma * sigma, tangential * tangential).asDiagonal() * E.transpose();
  f->P(2, 2) = sy2;
}

void RangeEkfEstimator::ProcessRange(const UwbRange& r, int* accepted) {
  const DroneId other = r.from == self_ ? r.to : r.from;
  if (!std::isfinite(r.range_m)) return;
  if (!inputs_.count(self_) || !inputs_.count(other)) {
    ++ranges_without_inputs_;
    return;
  }
  const double sigma =
      std::isfinite(r.std_m) && r.std_m > 0.0 ? r.std_m : options_.default_range_std_m;
  const double dz = HeightAt(other, r.t) - HeightAt(self_, r.t);
  auto [it, created] = filters_.try_emplace(other);
  Filter& f = it->second;
  if (created) {
    Reset(&f, r.t, r.range_m, sigma, dz);
    init_events_.push_back({r.t, self_, other, false, 0.0});
    if (options_.init == EkfOptions::Init::kRangeCircle) return;  // r is used up
  } else {
    Propagate(other, r.t, &f);  // a late range (r.t < f.t) updates the current state
  }

  Eigen::RowVector3d H;
  const double innovation = r.range_m - PredictRange(f.x, dz, &H);
  const double S = (H * f.P * H.transpose())(0, 0) + sigma * sigma;
  if (options_.innovation_gate_chi2 > 0.0 &&
      innovation * innovation > options_.innovation_gate_chi2 * S) {
    ++f.rejected;
    if (f.consecutive_rejections++ == 0) f.first_rejection_t = r.t;
    const bool too_many = options_.max_consecutive_rejections > 0 &&
                          f.consecutive_rejections >= options_.max_consecutive_rejections;
    const bool too_long = options_.lost_after_s > 0 &&
                          f.consecutive_rejections >= options_.min_rejections_to_restart &&
                          r.t - f.first_rejection_t >= options_.lost_after_s;
    if (too_many || too_long) {
      Reset(&f, f.t, r.range_m, sigma, dz);
      init_events_.push_back({f.t, self_, other, true, 0.0});
    }
    return;
  }
  const Eigen::Vector3d K = f.P * H.transpose() / S;
  f.x += K * innovation;
  f.x[2] = WrapAngle(f.x[2]);
  // Joseph form: P stays positive definite despite the huge initial P and a
  // small σ.
  const Eigen::Matrix3d I_KH = Eigen::Matrix3d::Identity() - K * H;
  f.P = I_KH * f.P * I_KH.transpose() + (sigma * sigma) * K * K.transpose();
  f.P = 0.5 * (f.P + f.P.transpose()).eval();
  ++f.accepted;
  ++*accepted;
  f.consecutive_rejections = 0;
  f.has_update = true;
}

RelativeEstimate RangeEkfEstimator::Output(DroneId target, const RelativeState& x, Time t,
                                           RelativeEstimate::Kind kind) const {
  RelativeEstimate e;
  e.t = t;
  e.observer = self_;
  e.target = target;
  e.pose = Pose4(x[0], x[1], HeightAt(target, t) - HeightAt(self_, t), x[2]);
  e.kind = kind;
  return e;
}

void RangeEkfEstimator::Advance(Time now, std::vector<RelativeEstimate>* solves) {
  if (!pending_ranges_.empty()) {
    const auto start = std::chrono::steady_clock::now();
    std::stable_sort(pending_ranges_.begin(), pending_ranges_.end(),
                     [](const UwbRange& a, const UwbRange& b) { return a.t < b.t; });
    int accepted = 0;
    for (const UwbRange& r : pending_ranges_) ProcessRange(r, &accepted);
    SolveStats stats;
    stats.t = now;
    stats.observer = self_;
    stats.iterations = static_cast<int>(pending_ranges_.size());
    stats.residuals_before_pruning = static_cast<int>(pending_ranges_.size());
    stats.residuals = accepted;
    stats.variables_before_pruning = stats.variables = 3 * static_cast<int>(filters_.size());
    stats.solve_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    solve_stats_.push_back(stats);
    pending_ranges_.clear();
  }
  for (auto& [target, f] : filters_) {
    if (f.has_update && f.t - f.last_solve_t >= options_.solve_period_s - 1e-9) {
      solves->push_back(Output(target, f.x, f.t, RelativeEstimate::Kind::kSolve));
      f.last_solve_t = f.t;
      f.has_update = false;
    }
    Propagate(target, now - options_.max_range_latency_s, &f);
  }
}

void RangeEkfEstimator::Predict(Time now, std::vector<RelativeEstimate>* out) const {
  for (const auto& [target, f] : filters_) {
    Filter g = f;
    Propagate(target, now, &g);
    // Stamped `now` even when stale inputs stopped the propagation short.
    out->push_back(Output(target, g.x, now, RelativeEstimate::Kind::kPrediction));
  }
}

std::vector<InitEvent> RangeEkfEstimator::TakeInitEvents() {
  return std::exchange(init_events_, {});
}

std::vector<SolveStats> RangeEkfEstimator::TakeSolveStats() {
  return std::exchange(solve_stats_, {});
}

std::vector<DroneId> RangeEkfEstimator::Targets() const {
  std::vector<DroneId> ids;
  for (const auto& [id, f] : filters_) ids.push_back(id);
  return ids;
}

bool RangeEkfEstimator::GetFilter(DroneId target, FilterView* view) const {
  auto it = filters_.find(target);
  if (it == filters_.end()) return false;
  view->t = it->second.t;
  view->x = it->second.x;
  view->P = it->second.P;
  view->accepted = it->second.accepted;
  view->rejected = it->second.rejected;
  return true;
}

}  // namespace swarmfuse::baselines
