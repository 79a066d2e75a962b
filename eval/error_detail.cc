#include "eval/error_detail.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "eval/statistics.h"

namespace swarmfuse::eval {
namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

using PairKey = std::pair<DroneId, DroneId>;

// APE and RPE errors of one pair and stream, or of a pool of them.
struct Errors {
  std::vector<double> ape_pos, ape_yaw;
  RpeErrors rpe;

  void Append(const Errors& o) {
    ape_pos.insert(ape_pos.end(), o.ape_pos.begin(), o.ape_pos.end());
    ape_yaw.insert(ape_yaw.end(), o.ape_yaw.begin(), o.ape_yaw.end());
    rpe.pos_m.insert(rpe.pos_m.end(), o.rpe.pos_m.begin(), o.rpe.pos_m.end());
    rpe.yaw_deg.insert(rpe.yaw_deg.end(), o.rpe.yaw_deg.begin(), o.rpe.yaw_deg.end());
  }
  StreamDetail Finish() const {
    return {Summarize(ape_pos), Summarize(ape_yaw), Summarize(rpe.pos_m), Summarize(rpe.yaw_deg)};
  }
};

Errors ErrorsOf(const std::vector<ScoredSample>& samples, double delta_m) {
  Errors e;
  for (const ScoredSample& s : samples) {
    const Vector4 d = SampleError(s);
    e.ape_pos.push_back(d.head<3>().norm());
    e.ape_yaw.push_back(std::abs(d[3]) * kDegPerRad);
  }
  e.rpe = RelativePoseErrors(samples, delta_m);
  return e;
}

nlohmann::json DistributionJson(const Distribution& d) {
  return {{"n", d.n},     {"rmse", d.rmse}, {"mean", d.mean}, {"median", d.median},
          {"std", d.std}, {"min", d.min},   {"max", d.max}};
}

void AddStream(const StreamDetail& s, nlohmann::json& j) {
  j["ape_pos_m"] = DistributionJson(s.ape_pos_m);
  j["ape_yaw_deg"] = DistributionJson(s.ape_yaw_deg);
  j["rpe_pos_m"] = DistributionJson(s.rpe_pos_m);
  j["rpe_yaw_deg"] = DistributionJson(s.rpe_yaw_deg);
}

}  // namespace

Distribution Summarize(const std::vector<double>& errors) {
  Distribution d;
  d.n = errors.size();
  if (errors.empty()) return d;
  double sum = 0, sq = 0;
  for (double e : errors) {
    sum += e;
    sq += e * e;
  }
  d.mean = sum / d.n;
  d.rmse = std::sqrt(sq / d.n);
  double var = 0;
  for (double e : errors) var += (e - d.mean) * (e - d.mean);
  d.std = std::sqrt(var / d.n);
  const auto [lo, hi] = std::minmax_element(errors.begin(), errors.end());
  d.min = *lo;
  d.max = *hi;
  d.median = Quantile(errors, 0.5);
  return d;
}

RpeErrors RelativePoseErrors(const std::vector<ScoredSample>& samples, double delta_m) {
  // The marks, as evo's filter_pairs_by_path (consecutive pairs) on the truth.
  std::vector<size_t> marks;
  double path = 0.0;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (i > 0) path += (samples[i].truth->p() - samples[i - 1].truth->p()).norm();
    if (path >= delta_m) {
      marks.push_back(i);
      path = 0.0;
    }
  }
  RpeErrors out;
  for (size_t k = 1; k < marks.size(); ++k) {
    const ScoredSample& a = samples[marks[k - 1]];
    const ScoredSample& b = samples[marks[k]];
    const Pose4 q = Between(*a.truth, *b.truth);
    const Pose4 p = Between(a.estimate, b.estimate);
    const Pose4 e = Between(q, p);
    out.pos_m.push_back(e.p().norm());
    out.yaw_deg.push_back(std::abs(e.yaw()) * kDegPerRad);
  }
  return out;
}

EvalDetail EvaluateDetail(const std::vector<ScoredSample>& samples,
                          const std::vector<DroneId>& drones, double rpe_delta_m) {
  // Split by pair and stream (ScoredSamples keeps each group contiguous and
  // time-sorted; grouping here does not rely on it).
  std::map<PairKey, std::pair<std::vector<ScoredSample>, std::vector<ScoredSample>>> groups;
  for (const ScoredSample& s : samples) {
    auto& g = groups[{s.observer, s.target}];
    (s.kind == RelativeEstimate::Kind::kSolve ? g.second : g.first).push_back(s);
  }
  EvalDetail detail;
  detail.rpe_delta_m = rpe_delta_m;
  Errors all_rt, all_solve;
  for (DroneId k : drones) {
    for (DroneId i : drones) {
      if (i == k) continue;
      PairDetail p;
      p.observer = k;
      p.target = i;
      if (auto it = groups.find({k, i}); it != groups.end()) {
        const Errors rt = ErrorsOf(it->second.first, rpe_delta_m);
        const Errors so = ErrorsOf(it->second.second, rpe_delta_m);
        p.realtime = rt.Finish();
        p.solve = so.Finish();
        all_rt.Append(rt);
        all_solve.Append(so);
      }
      detail.pairs.push_back(p);
    }
  }
  detail.realtime = all_rt.Finish();
  detail.solve = all_solve.Finish();
  return detail;
}

void AddDetailToJson(const EvalDetail& d, nlohmann::json& j) {
  j["rpe_delta_m"] = d.rpe_delta_m;
  AddStream(d.realtime, j["overall"]);
  AddStream(d.solve, j["overall_solve"]);
  auto& pairs = j["pairs"];
  for (const PairDetail& p : d.pairs) {
    for (auto& pj : pairs) {
      if (pj.value("observer", -1) != p.observer || pj.value("target", -1) != p.target) continue;
      AddStream(p.realtime, pj);
      AddStream(p.solve, pj["solve"]);
    }
  }
}

std::string FormatDetail(const EvalDetail& d) {
  std::string s = fmt::format(
      "real-time stream: APE and RPE over {:g} m of the relative path (evo's statistics)\n",
      d.rpe_delta_m);
  s +=
      fmt::format("{:>8} {:>6} | {:>8} {:>8} {:>8} {:>8} {:>8} | {:>8} {:>8} | {:>8} {:>8} {:>6}\n",
                  "observer", "target", "rmse [m]", "mean", "median", "std", "max", "yaw rmse",
                  "yaw max", "RPE [m]", "RPE [°]", "pairs");
  auto row = [&](const std::string& a, const std::string& b, const StreamDetail& x) {
    s += fmt::format(
        "{:>8} {:>6} | {:8.3f} {:8.3f} {:8.3f} {:8.3f} {:8.3f} | {:8.2f} {:8.2f} | {:8.3f} "
        "{:8.2f} {:6}\n",
        a, b, x.ape_pos_m.rmse, x.ape_pos_m.mean, x.ape_pos_m.median, x.ape_pos_m.std,
        x.ape_pos_m.max, x.ape_yaw_deg.rmse, x.ape_yaw_deg.max, x.rpe_pos_m.rmse,
        x.rpe_yaw_deg.rmse, x.rpe_pos_m.n);
  };
  for (const PairDetail& p : d.pairs) {
    row(std::to_string(p.observer), std::to_string(p.target), p.realtime);
  }
  row("all", "", d.realtime);
  return s;
}

}  // namespace swarmfuse::eval
