#include "eval/metrics.h"

#include <fmt/format.h>

#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <stdexcept>

#include "eval/statistics.h"

namespace swarmfuse::eval {

void ErrorAccumulator::Add(const Pose4& estimate, const Pose4& truth, bool z_ambiguous) {
  const Vector4 e = estimate.Boxminus(truth);
  sx_ += e[0] * e[0];
  sy_ += e[1] * e[1];
  sz_ += e[2] * e[2];
  syaw_ += e[3] * e[3];
  abs_pos_ += e.head<3>().norm();
  abs_yaw_ += std::abs(e[3]);
  abs_xy_ += e.head<2>().norm();
  n_z_ambiguous_ += z_ambiguous ? 1 : 0;
  ++n_;
}

void ErrorAccumulator::Merge(const ErrorAccumulator& o) {
  n_ += o.n_;
  sx_ += o.sx_;
  sy_ += o.sy_;
  sz_ += o.sz_;
  syaw_ += o.syaw_;
  abs_pos_ += o.abs_pos_;
  abs_yaw_ += o.abs_yaw_;
  abs_xy_ += o.abs_xy_;
  n_z_ambiguous_ += o.n_z_ambiguous_;
}

ErrorStats ErrorAccumulator::Finish() const {
  ErrorStats s;
  s.n = n_;
  if (n_ == 0) return s;
  s.rmse_x_m = std::sqrt(sx_ / n_);
  s.rmse_y_m = std::sqrt(sy_ / n_);
  s.rmse_z_m = std::sqrt(sz_ / n_);
  s.rmse_yaw_deg = std::sqrt(syaw_ / n_) * 180.0 / M_PI;
  s.rmse_pos_m = std::sqrt((sx_ + sy_ + sz_) / n_);
  s.mae_pos_m = abs_pos_ / n_;
  s.mae_yaw_deg = abs_yaw_ / n_ * 180.0 / M_PI;
  s.rmse_xy_m = std::sqrt((sx_ + sy_) / n_);
  s.mae_xy_m = abs_xy_ / n_;
  s.z_ambiguous_share = static_cast<double>(n_z_ambiguous_) / n_;
  return s;
}

GroundTruth::GroundTruth(const SwarmLog& log, double max_gap_s) : max_gap_(max_gap_s) {
  for (const auto& g : log.groundtruth) by_drone_[g.drone].push_back(g);
  for (auto& [d, v] : by_drone_) {
    std::stable_sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
  }
}

std::optional<Pose4> GroundTruth::World(DroneId d, Time t) const {
  auto it = by_drone_.find(d);
  if (it == by_drone_.end() || it->second.empty()) return std::nullopt;
  const auto& v = it->second;
  auto hi = std::lower_bound(v.begin(), v.end(), t,
                             [](const GroundTruthSample& s, Time x) { return s.t < x; });
  if (hi == v.end()) return std::nullopt;
  if (hi->t == t) return Pose4FromPose6(hi->p, hi->q);
  if (hi == v.begin()) return std::nullopt;
  const auto lo = hi - 1;
  if (hi->t - lo->t > max_gap_) return std::nullopt;
  const double u = (t - lo->t) / (hi->t - lo->t);
  return Pose4FromPose6((1 - u) * lo->p + u * hi->p, lo->q.slerp(u, hi->q));
}

std::optional<Pose4> GroundTruth::Relative(DroneId observer, DroneId target, Time t) const {
  const auto a = World(observer, t), b = World(target, t);
  if (!a || !b) return std::nullopt;
  return Between(*a, *b);
}

double GroundTruth::PathLength(DroneId d) const {
  auto it = by_drone_.find(d);
  if (it == by_drone_.end()) return 0.0;
  double len = 0;
  for (size_t i = 1; i < it->second.size(); ++i) {
    len += (it->second[i].p - it->second[i - 1].p).norm();
  }
  return len;
}

namespace {

constexpr double kCoverageBinS = 0.1;

// Marks the 0.1 s bins of [t0, t1] that hold a scored estimate.
class Coverage {
 public:
  Coverage(Time t0, Time t1)
      : t0_(t0),
        bins_(static_cast<size_t>(std::max(0.0, std::ceil((t1 - t0) / kCoverageBinS))) + 1) {}
  void Add(Time t) {
    const double b = std::floor((t - t0_) / kCoverageBinS);
    if (b >= 0 && b < static_cast<double>(bins_.size())) bins_[static_cast<size_t>(b)] = true;
  }
  double Fraction() const {
    return static_cast<double>(std::count(bins_.begin(), bins_.end(), true)) / bins_.size();
  }
  double LongestGapAfterFirst() const {
    size_t longest = 0, run = 0;
    bool started = false;
    for (bool b : bins_) {
      started = started || b;
      run = b ? 0 : run + started;
      longest = std::max(longest, run);
    }
    return longest * kCoverageBinS;
  }

 private:
  Time t0_;
  std::vector<bool> bins_;
};

std::pair<double, double> SpanOf(const std::vector<double>& t) {
  if (t.empty()) return {NAN, NAN};
  return {*std::min_element(t.begin(), t.end()), *std::max_element(t.begin(), t.end())};
}

nlohmann::json NeesJson(const NeesStats& s) {
  return {{"n", s.n}, {"mean", s.mean}, {"inside_95", s.inside_95}};
}

nlohmann::json StatsJson(const ErrorStats& s) {
  return {{"n", s.n},
          {"rmse_x_m", s.rmse_x_m},
          {"rmse_y_m", s.rmse_y_m},
          {"rmse_z_m", s.rmse_z_m},
          {"rmse_yaw_deg", s.rmse_yaw_deg},
          {"rmse_pos_m", s.rmse_pos_m},
          {"mae_pos_m", s.mae_pos_m},
          {"mae_yaw_deg", s.mae_yaw_deg},
          {"rmse_xy_m", s.rmse_xy_m},
          {"mae_xy_m", s.mae_xy_m},
          {"z_ambiguous_share", s.z_ambiguous_share}};
}

}  // namespace

double NeesBound95() {
  static const double bound =
      boost::math::quantile(boost::math::chi_squared_distribution<double>(4.0), 0.95);
  return bound;
}

bool NeesAccumulator::Add(const Pose4& estimate, const Matrix4& covariance, const Pose4& truth) {
  const Eigen::LLT<Matrix4> llt(covariance);
  if (llt.info() != Eigen::Success) return false;
  const Vector4 e = estimate.Boxminus(truth);
  const double nees = e.dot(llt.solve(e));
  ++n_;
  sum_ += nees;
  inside_ += nees <= NeesBound95();
  return true;
}

void NeesAccumulator::Merge(const NeesAccumulator& o) {
  n_ += o.n_;
  inside_ += o.inside_;
  sum_ += o.sum_;
}

NeesStats NeesAccumulator::Finish() const {
  NeesStats s;
  s.n = n_;
  if (n_ == 0) return s;
  s.mean = sum_ / n_;
  s.inside_95 = static_cast<double>(inside_) / n_;
  return s;
}

namespace {

// The log's duration (its VIO span) and each drone's path length; returns
// the VIO span [t0, t1].
std::pair<Time, Time> AddDurationAndPaths(const SwarmLog& log, const GroundTruth& gt,
                                          EvalReport* report) {
  Time t0 = 1e300, t1 = -1e300;
  for (const auto& v : log.vio) {
    t0 = std::min(t0, v.t);
    t1 = std::max(t1, v.t);
  }
  report->duration_s = std::max(0.0, t1 - t0);
  for (DroneId d : log.meta.drones) {
    report->traj_length_m[d] = gt.PathLength(d);
    report->total_traj_length_m += report->traj_length_m[d];
  }
  return {t0, t1};
}

void AddSolveTimes(const ReplayResult& result, EvalReport* report) {
  std::vector<double> ms;
  for (const auto& s : result.solves) ms.push_back(s.solve_ms);
  report->solves = ms.size();
  // No solves (the baselines) read as 0 ms in the reports.
  report->solve_ms_median = ms.empty() ? 0.0 : Median(ms);
  report->solve_ms_p95 = ms.empty() ? 0.0 : Quantile(ms, 0.95);
  report->solve_ms_max = ms.empty() ? 0.0 : *std::max_element(ms.begin(), ms.end());
}

}  // namespace

EvalReport Evaluate(const SwarmLog& log, const ReplayResult& result, const EvalOptions& options) {
  if (log.groundtruth.empty()) {
    throw std::invalid_argument("the log has no groundtruth.csv: nothing to evaluate against");
  }
  const GroundTruth gt(log, options.max_gt_gap_s);
  EvalReport report;
  const auto [t0, t1] = AddDurationAndPaths(log, gt, &report);
  std::map<std::pair<DroneId, DroneId>, double> init_at;
  for (const auto& e : result.init_events) {
    auto key = std::make_pair(e.observer, e.target);
    if (!init_at.count(key)) init_at[key] = e.t;
  }
  std::map<std::pair<DroneId, DroneId>, std::pair<ErrorAccumulator, ErrorAccumulator>> acc;
  std::map<std::pair<DroneId, DroneId>, NeesAccumulator> nees;
  std::map<std::pair<DroneId, DroneId>, Coverage> coverage;
  std::vector<double> est_t, gt_t;
  for (const auto& g : log.groundtruth) gt_t.push_back(g.t);
  for (const auto& e : result.estimates) {
    est_t.push_back(e.t);
    const auto key = std::make_pair(e.observer, e.target);
    auto it = init_at.find(key);
    if (it != init_at.end() && e.t < it->second + options.settle_s) continue;
    const auto truth = gt.Relative(e.observer, e.target, e.t);
    if (!truth) continue;
    auto& a = acc[key];
    (e.kind == RelativeEstimate::Kind::kSolve ? a.second : a.first)
        .Add(e.pose, *truth, e.z_ambiguous);
    if (e.covariance) nees[key].Add(e.pose, *e.covariance, *truth);
    if (e.kind == RelativeEstimate::Kind::kPrediction) {
      coverage.try_emplace(key, t0, std::max(t0, t1)).first->second.Add(e.t);
    }
  }
  std::tie(report.estimates_t_begin, report.estimates_t_end) = SpanOf(est_t);
  std::tie(report.groundtruth_t_begin, report.groundtruth_t_end) = SpanOf(gt_t);
  ErrorAccumulator all_rt, all_solve;
  NeesAccumulator all_nees;
  for (DroneId k : log.meta.drones) {
    for (DroneId i : log.meta.drones) {
      if (i == k) continue;
      PairReport p;
      p.observer = k;
      p.target = i;
      auto a = acc.find({k, i});
      if (a != acc.end()) {
        p.realtime = a->second.first.Finish();
        p.solve = a->second.second.Finish();
        all_rt.Merge(a->second.first);
        all_solve.Merge(a->second.second);
      }
      if (auto n = nees.find({k, i}); n != nees.end()) {
        p.nees = n->second.Finish();
        all_nees.Merge(n->second);
      }
      if (auto c = coverage.find({k, i}); c != coverage.end()) {
        p.scored_fraction = c->second.Fraction();
        p.longest_unscored_gap_s = c->second.LongestGapAfterFirst();
      }
      report.scored_fraction += p.scored_fraction;
      auto it = init_at.find({k, i});
      if (it != init_at.end()) {
        p.init_time_s = it->second - t0;
        report.init_time_s = std::max(report.init_time_s, p.init_time_s);
      } else {
        ++report.uninitialized_pairs;
      }
      report.pairs.push_back(p);
    }
  }
  if (!report.pairs.empty()) report.scored_fraction /= report.pairs.size();
  report.realtime = all_rt.Finish();
  report.solve = all_solve.Finish();
  report.nees = all_nees.Finish();
  AddSolveTimes(result, &report);
  return report;
}

nlohmann::json ToJson(const EvalReport& r) {
  nlohmann::json j;
  j["overall"] = StatsJson(r.realtime);
  j["overall_solve"] = StatsJson(r.solve);
  // Flat copies of the headline numbers, for scripts.
  for (const char* f : {"rmse_x_m", "rmse_y_m", "rmse_z_m", "rmse_yaw_deg", "rmse_pos_m"}) {
    j[f] = j["overall"][f];
  }
  j["traj_length_m"] = r.total_traj_length_m;
  nlohmann::json per_drone = nlohmann::json::object();
  for (const auto& [d, len] : r.traj_length_m) per_drone[std::to_string(d)] = len;
  j["traj_length_per_drone_m"] = per_drone;
  j["duration_s"] = r.duration_s;
  j["solve_ms_median"] = r.solve_ms_median;
  j["solve_ms_p95"] = r.solve_ms_p95;
  j["solve_ms_max"] = r.solve_ms_max;
  j["solves"] = r.solves;
  j["init_time_s"] = r.init_time_s;
  j["uninitialized_pairs"] = r.uninitialized_pairs;
  j["scored_fraction"] = r.scored_fraction;
  j["nees"] = NeesJson(r.nees);
  j["nees_bound_95"] = NeesBound95();
  nlohmann::json pairs = nlohmann::json::array();
  for (const auto& p : r.pairs) {
    nlohmann::json pj = StatsJson(p.realtime);
    pj["observer"] = p.observer;
    pj["target"] = p.target;
    pj["solve"] = StatsJson(p.solve);
    pj["init_time_s"] = p.init_time_s;
    pj["scored_fraction"] = p.scored_fraction;
    pj["longest_unscored_gap_s"] = p.longest_unscored_gap_s;
    pj["nees"] = NeesJson(p.nees);
    pairs.push_back(pj);
  }
  j["pairs"] = pairs;
  return j;
}

std::string NothingScoredMessage(const EvalReport& r) {
  if (std::isnan(r.estimates_t_begin)) return "nothing was scored: the results hold no estimate";
  return fmt::format(
      "nothing was scored: no estimate overlaps the ground truth (estimates span [{:.3f}, "
      "{:.3f}] s, ground truth [{:.3f}, {:.3f}] s; an estimate needs the ground truth of both "
      "drones around its time)",
      r.estimates_t_begin, r.estimates_t_end, r.groundtruth_t_begin, r.groundtruth_t_end);
}

namespace {

// The pooled NEES against its 95% interval for n samples (χ²_{4n}/n): above
// it the estimator is overconfident, below it too cautious.
std::string FormatNees(const NeesStats& n) {
  const boost::math::chi_squared_distribution<double> mean_dist(4.0 * n.n);
  const double lo = boost::math::quantile(mean_dist, 0.025) / n.n;
  const double hi = boost::math::quantile(mean_dist, 0.975) / n.n;
  const char* verdict = n.mean > hi ? "overconfident" : n.mean < lo ? "too cautious" : "consistent";
  return fmt::format(
      "consistency: {} solve outputs with covariance, NEES mean {:.2f} (95% interval for a "
      "consistent estimator [{:.2f}, {:.2f}]: {}), {:.1f}% inside the 95% bound {:.2f}\n",
      n.n, n.mean, lo, hi, verdict, 100 * n.inside_95, NeesBound95());
}

}  // namespace

std::string FormatReport(const EvalReport& r) {
  std::string s;
  s += fmt::format("duration {:.1f} s, trajectory length {:.1f} m (", r.duration_s,
                   r.total_traj_length_m);
  bool first = true;
  for (const auto& [d, len] : r.traj_length_m) {
    s += fmt::format("{}drone {}: {:.1f} m", first ? "" : ", ", d, len);
    first = false;
  }
  s += ")\n";
  s += fmt::format("{:>8} {:>6} | {:>8} {:>8} {:>8} {:>8} {:>8} | {:>8} {:>8} | {:>7} | {:>7}\n",
                   "observer", "target", "x [m]", "y [m]", "z [m]", "yaw [°]", "pos [m]", "solve",
                   "pos [m]", "init s", "scored");
  // Nothing scored prints as n/a: an RMSE of 0.000 would read as perfect.
  const auto num = [](const ErrorStats& e, double v, int decimals) {
    return e.n ? fmt::format("{:8.{}f}", v, decimals) : fmt::format("{:>8}", "n/a");
  };
  auto row = [&](const std::string& a, const std::string& b, const ErrorStats& rt,
                 const ErrorStats& so, double init, double scored) {
    s += fmt::format("{:>8} {:>6} | {} {} {} {} {} | {:>8} {} | {:7.1f} | {:6.1f}%\n", a, b,
                     num(rt, rt.rmse_x_m, 3), num(rt, rt.rmse_y_m, 3), num(rt, rt.rmse_z_m, 3),
                     num(rt, rt.rmse_yaw_deg, 2), num(rt, rt.rmse_pos_m, 3), "",
                     num(so, so.rmse_pos_m, 3), init, 100 * scored);
  };
  for (const auto& p : r.pairs) {
    row(std::to_string(p.observer), std::to_string(p.target), p.realtime, p.solve, p.init_time_s,
        p.scored_fraction);
  }
  row("all", "", r.realtime, r.solve, r.init_time_s, r.scored_fraction);
  s += fmt::format("solves: {}  solve time median {:.2f} ms, p95 {:.2f} ms, max {:.2f} ms\n",
                   r.solves, r.solve_ms_median, r.solve_ms_p95, r.solve_ms_max);
  if (r.realtime.z_ambiguous_share > 0) {
    s += fmt::format(
        "z ambiguous: {:.1f}% of the real-time samples flagged (above or below not yet told "
        "apart); horizontal RMSE {:.3f} m\n",
        100 * r.realtime.z_ambiguous_share, r.realtime.rmse_xy_m);
  }
  if (r.nees.n > 0) s += FormatNees(r.nees);
  if (r.uninitialized_pairs > 0) {
    s += fmt::format("warning: {} pair(s) never initialized\n", r.uninitialized_pairs);
  }
  for (const auto& p : r.pairs) {
    if (p.longest_unscored_gap_s > kUnscoredGapWarningS) {
      s += fmt::format("warning: pair {} → {} went {:.1f} s without a scored estimate\n",
                       p.observer, p.target, p.longest_unscored_gap_s);
    }
  }
  return s;
}

}  // namespace swarmfuse::eval
