#include "estimator/health_monitor.h"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>

namespace swarmfuse {

HealthMonitor::HealthMonitor(HealthOptions options, InitSensors sensors)
    : options_(options), sensors_(sensors) {}

std::vector<DroneId> HealthMonitor::LostDrones(const Window& window,
                                               const SlidingWindowGraph& graph,
                                               const DroneStates& drones) const {
  std::vector<DroneId> lost;
  if (options_.lost_gated_fraction <= 0) return lost;
  auto ready = [&](DroneId a, DroneId b) {
    return drones.IsInitialized(a) && drones.IsInitialized(b);
  };
  auto in_graph = [&](MeasurementId id) { return graph.FactorOf(id).has_value(); };
  for (const auto& [d, st] : drones.all()) {
    if (!st.initialized) continue;
    int used = 0, gated = 0;
    for (const auto& kf : window) {
      if (sensors_.ranges) {
        for (const auto& m : kf.ranges) {
          if ((m.i != d && m.j != d) || !ready(m.i, m.j)) continue;
          used += in_graph(m.id);
          gated += kf.refused.count(m.id);
        }
      }
      if (sensors_.detections) {
        for (const auto& m : kf.detections) {
          if ((m.observer != d && m.target != d) || !ready(m.observer, m.target)) continue;
          const bool in = in_graph(m.id);
          used += in;
          gated += !in;  // refused by the detection gate
        }
      }
    }
    if (gated >= options_.lost_min_gated &&
        gated >= options_.lost_gated_fraction * (used + gated)) {
      lost.push_back(d);
    }
  }
  return lost;
}

bool HealthMonitor::Diverged(DroneId d, std::pair<double, int> raw_errors) {
  const auto [sum, n] = raw_errors;
  int& bad = bad_solves_[d];
  if (n >= kMinHealthResiduals && sum / n > options_.reinit_normalized_cost) {
    return ++bad >= options_.reinit_solves;
  }
  bad = 0;
  return false;
}

}  // namespace swarmfuse

namespace swarmfuse {
namespace {

// Robust Gauss-Newton iterations for the shift (3 unknowns: a few suffice).
constexpr int kInnovationIterations = 8;
// Cauchy scale of the innovation test's rows (in σ): NLOS ranges and false
// detections must not make a shift.
constexpr double kInnovationCauchy = 2.0;
// Each clock window needs this many arrivals of a drone to judge it.
constexpr int kMinClockSamples = 20;

// Stacks row i's whitened residual and 1×3 / 3×3 Jacobian at shift δ.
void Linearize(const InnovationRow& r, const Eigen::Vector3d& delta, Eigen::VectorXd* res,
               Eigen::MatrixXd* jac) {
  if (r.is_range) {
    const Eigen::Vector3d d = r.a + delta - r.b;
    const double n = std::max(d.norm(), 1e-6);
    res->resize(1);
    (*res)[0] = (n - r.range) / r.sigma;
    *jac = (d / n).transpose() / r.sigma;
    return;
  }
  *res = r.L * (r.e + r.J * delta);
  *jac = r.L * r.J;
}

}  // namespace

Innovation HealthMonitor::TestInnovation(const std::vector<InnovationRow>& rows) const {
  Innovation out;
  out.rows = static_cast<int>(rows.size());
  if (options_.jump_false_alarm <= 0 || out.rows < kMinHealthResiduals) return out;
  Eigen::Vector3d delta = Eigen::Vector3d::Zero();
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  Eigen::VectorXd res;
  Eigen::MatrixXd jac;
  for (int it = 0; it < kInnovationIterations; ++it) {
    H.setZero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (const auto& r : rows) {
      Linearize(r, delta, &res, &jac);
      const double s = res.squaredNorm() / (kInnovationCauchy * kInnovationCauchy);
      const double w = 1.0 / (1.0 + s);  // Cauchy weight
      H += w * jac.transpose() * jac;
      g += w * jac.transpose() * res;
    }
    // A little damping: directions the rows do not see stay at 0.
    delta -= (H + 1e-6 * Eigen::Matrix3d::Identity()).ldlt().solve(g);
  }
  const double sp = options_.jump_prediction_sigma_m;
  const Eigen::Matrix3d cov =
      (H + 1e-6 * Eigen::Matrix3d::Identity()).inverse() + sp * sp * Eigen::Matrix3d::Identity();
  out.shift = delta;
  out.chi2 = delta.dot(cov.ldlt().solve(delta));
  const boost::math::chi_squared chi2_3(3);
  out.significant =
      out.chi2 > boost::math::quantile(boost::math::complement(chi2_3, options_.jump_false_alarm));
  return out;
}

std::optional<HealthEvent> HealthMonitor::CheckStream(DroneId d, Time latest_vio, Time now) {
  if (options_.silent_after_s <= 0) return std::nullopt;
  bool& silent = silent_[d];
  const bool quiet = now - latest_vio > options_.silent_after_s;
  if (quiet == silent) return std::nullopt;
  silent = quiet;
  if (quiet) {
    return HealthEvent{
        now,      0,          d,
        "silent", latest_vio, fmt::format("drone {} silent since t = {:.2f} s", d, latest_vio)};
  }
  return HealthEvent{
      now, 0, d, "back", latest_vio, fmt::format("drone {} back at t = {:.2f} s", d, latest_vio)};
}

void HealthMonitor::OnArrival(DroneId sender, Time stamp, Time now) {
  if (options_.clock_window_s <= 0 || !std::isfinite(stamp)) return;
  if (std::isnan(clock_window_start_)) clock_window_start_ = now;
  auto [it, fresh] = least_delay_.try_emplace(sender, now - stamp);
  if (!fresh) it->second = std::min(it->second, now - stamp);
  ++clock_samples_[sender];
}

std::vector<HealthEvent> HealthMonitor::CheckClocks(Time now) {
  std::vector<HealthEvent> out;
  if (std::isnan(clock_window_start_) || now - clock_window_start_ < options_.clock_window_s) {
    return out;
  }
  std::map<DroneId, double> judged;
  for (const auto& [d, delay] : least_delay_) {
    if (clock_samples_[d] >= kMinClockSamples) judged[d] = delay;
  }
  auto warn = [&](DroneId d, const std::string& kind, double value, std::string msg) {
    if (std::exchange(clock_warned_[{d, kind}], true)) return;
    out.push_back(HealthEvent{now, 0, d, kind, value, std::move(msg)});
  };
  for (const auto& [d, delay] : judged) {
    if (options_.clock_ahead_s > 0 && delay < -options_.clock_ahead_s) {
      warn(d, "clock_ahead", -delay,
           fmt::format("drone {}'s stamps run {:.0f} ms ahead of this drone's clock (messages "
                       "arrive before their time): its clock offset is not estimated",
                       d, -delay * 1e3));
    }
    std::vector<double> others;
    for (const auto& [o, od] : judged) {
      if (o != d) others.push_back(od);
    }
    // A median of fewer than three drones is not one.
    if (options_.clock_offset_warn_s <= 0 || others.size() < 3) continue;
    std::nth_element(others.begin(), others.begin() + others.size() / 2, others.end());
    const double offset = others[others.size() / 2] - delay;  // > 0: d runs ahead
    if (std::abs(offset) > options_.clock_offset_warn_s) {
      warn(d, "clock_offset", offset,
           fmt::format("drone {}'s stamps are {:.0f} ms {} the other drones' (least delays): "
                       "an inconsistent clock offset, not estimated",
                       d, std::abs(offset) * 1e3, offset > 0 ? "ahead of" : "behind"));
    }
  }
  least_delay_.clear();
  clock_samples_.clear();
  clock_window_start_ = now;
  return out;
}

}  // namespace swarmfuse
