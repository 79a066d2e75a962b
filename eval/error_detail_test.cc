#include "eval/error_detail.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "eval/samples.h"
#include "eval/testing_run.h"

namespace swarmfuse::eval {
namespace {

TEST(SummarizeTest, MatchesNumpyDefinitions) {
  // numpy: mean 2.5, median 2.5, std (ddof 0) sqrt(1.25), rmse sqrt(7.5).
  const Distribution d = Summarize({4.0, 1.0, 3.0, 2.0});
  EXPECT_EQ(d.n, 4u);
  EXPECT_DOUBLE_EQ(d.mean, 2.5);
  EXPECT_DOUBLE_EQ(d.median, 2.5);
  EXPECT_DOUBLE_EQ(d.std, std::sqrt(1.25));
  EXPECT_DOUBLE_EQ(d.rmse, std::sqrt(7.5));
  EXPECT_DOUBLE_EQ(d.min, 1.0);
  EXPECT_DOUBLE_EQ(d.max, 4.0);
  EXPECT_DOUBLE_EQ(Summarize({5.0, 1.0, 3.0}).median, 3.0);
  EXPECT_EQ(Summarize({}).n, 0u);
  EXPECT_EQ(Summarize({}).rmse, 0.0);
}

// ScoredSamples keeps Evaluate's selection (init + settle, truth present):
// same counts and RMSEs, pair by pair and pooled, with and without settle.
TEST(ScoredSamplesTest, SelectsWhatEvaluateScores) {
  const SwarmLog log = testing::MakeTruthLog();
  const ReplayResult run = testing::MakeRun(log);
  for (double settle : {0.0, 2.5}) {
    EvalOptions opts;
    opts.settle_s = settle;
    const EvalReport report = Evaluate(log, run, opts);
    const auto samples = ScoredSamples(log, run, opts);
    const EvalDetail d = EvaluateDetail(samples, log.meta.drones, 1.0);
    ASSERT_EQ(d.pairs.size(), report.pairs.size());
    for (size_t p = 0; p < d.pairs.size(); ++p) {
      EXPECT_EQ(d.pairs[p].observer, report.pairs[p].observer);
      EXPECT_EQ(d.pairs[p].realtime.ape_pos_m.n, report.pairs[p].realtime.n);
      EXPECT_EQ(d.pairs[p].solve.ape_pos_m.n, report.pairs[p].solve.n);
      EXPECT_NEAR(d.pairs[p].realtime.ape_pos_m.rmse, report.pairs[p].realtime.rmse_pos_m, 1e-12);
      EXPECT_NEAR(d.pairs[p].realtime.ape_yaw_deg.rmse, report.pairs[p].realtime.rmse_yaw_deg,
                  1e-10);
      EXPECT_NEAR(d.pairs[p].solve.ape_pos_m.rmse, report.pairs[p].solve.rmse_pos_m, 1e-12);
      EXPECT_GT(report.pairs[p].realtime.n, 1000u);
    }
    EXPECT_EQ(d.realtime.ape_pos_m.n, report.realtime.n);
    EXPECT_NEAR(d.realtime.ape_pos_m.rmse, report.realtime.rmse_pos_m, 1e-12);
    // Nothing before the pair's first initialization + settle, nothing past the truth.
    for (const ScoredSample& s : samples) {
      EXPECT_GE(s.t, 1.0 + s.observer + 0.5 * s.target + settle - 1e-12);
      EXPECT_LE(s.t, 20.0);
    }
  }
}

// An anchor node is estimated (its estimates are in the run) but not scored,
// by ScoredSamples as by Evaluate.
TEST(ScoredSamplesTest, AnAnchorIsNotScored) {
  SwarmLog log = testing::MakeTruthLog();
  const ReplayResult run = testing::MakeRun(log);
  log.meta.drones = {0, 1};
  log.meta.anchors = {2};
  const EvalReport report = Evaluate(log, run);
  const auto samples = ScoredSamples(log, run);
  ASSERT_FALSE(samples.empty());
  for (const ScoredSample& s : samples) ASSERT_TRUE(s.observer != 2 && s.target != 2);
  const EvalDetail d = EvaluateDetail(samples, log.meta.drones, 1.0);
  ASSERT_EQ(report.pairs.size(), 2u);
  EXPECT_EQ(d.realtime.ape_pos_m.n, report.realtime.n);
  EXPECT_NEAR(d.realtime.ape_pos_m.rmse, report.realtime.rmse_pos_m, 1e-12);
}

// The relative pose moves along x at 1 m/s (truth), sampled at 100 Hz.
std::vector<ScoredSample> Line(double scale, double yaw_deg_per_s) {
  std::vector<ScoredSample> s;
  for (int k = 0; k <= 1000; ++k) {
    const double t = 0.01 * k;
    ScoredSample x;
    x.t = t;
    x.truth = Pose4(t, 0, 0, 0);
    x.estimate = Pose4(scale * t, 0, 0, yaw_deg_per_s * t * M_PI / 180);
    s.push_back(x);
  }
  return s;
}

// An estimate 10 % too long: every 1 m RPE pair is 0.1 m off, 0° in yaw.
// Marks follow evo's rule (a mark once the path since the last reaches δ;
// δ = 0.999 m here so that 100 steps of 1 cm reach it despite rounding).
TEST(RelativePoseErrorTest, ScaleError) {
  const RpeErrors e = RelativePoseErrors(Line(1.1, 0.0), 0.999);
  ASSERT_EQ(e.pos_m.size(), 9u);  // marks at 1, 2, ..., 10 m
  for (size_t i = 0; i < e.pos_m.size(); ++i) {
    EXPECT_NEAR(e.pos_m[i], 0.1, 1e-9) << i;
    EXPECT_NEAR(e.yaw_deg[i], 0.0, 1e-9) << i;
  }
  EXPECT_TRUE(RelativePoseErrors(Line(1.1, 0.0), 20.0).pos_m.empty());  // no second mark
}

// An estimate turning 1°/s: each pair's yaw is 1° off, and its translation
// is seen from the estimate's own (rotated) frame at the pair's start a:
// ‖R(ψ_a)ᵀ·Δ − Δ‖ = 2 sin(ψ_a / 2) for Δ = 1 m, ψ_a = a° (as evo computes it).
TEST(RelativePoseErrorTest, YawRateErrorInTheEstimatesFrame) {
  const RpeErrors e = RelativePoseErrors(Line(1.0, 1.0), 0.999);
  ASSERT_EQ(e.pos_m.size(), 9u);
  for (size_t i = 0; i < e.pos_m.size(); ++i) {
    const double psi_a = (i + 1.0) * M_PI / 180;
    EXPECT_NEAR(e.yaw_deg[i], 1.0, 1e-9) << i;
    EXPECT_NEAR(e.pos_m[i], 2 * std::sin(psi_a / 2), 1e-9) << i;
  }
}

TEST(EvalDetailJsonTest, AddsFieldsAndKeepsTheStableOnes) {
  const SwarmLog log = testing::MakeTruthLog();
  const ReplayResult run = testing::MakeRun(log);
  const EvalReport report = Evaluate(log, run);
  const nlohmann::json before = ToJson(report);
  nlohmann::json j = before;
  AddDetailToJson(EvaluateDetail(ScoredSamples(log, run), log.meta.drones, 0.5), j);
  for (const auto& [key, value] : before.items()) {
    if (key == "overall" || key == "overall_solve" || key == "pairs") continue;
    EXPECT_EQ(j[key], value) << key;
  }
  for (const char* f : {"n", "rmse_x_m", "rmse_y_m", "rmse_z_m", "rmse_yaw_deg", "rmse_pos_m"}) {
    EXPECT_EQ(j["overall"][f], before["overall"][f]) << f;
    EXPECT_EQ(j["pairs"][3][f], before["pairs"][3][f]) << f;
    EXPECT_EQ(j["pairs"][3]["solve"][f], before["pairs"][3]["solve"][f]) << f;
  }
  EXPECT_EQ(j["rpe_delta_m"], 0.5);
  for (const char* f : {"ape_pos_m", "ape_yaw_deg", "rpe_pos_m", "rpe_yaw_deg"}) {
    for (const char* s : {"n", "rmse", "mean", "median", "std", "min", "max"}) {
      EXPECT_TRUE(j["overall"][f].contains(s)) << f << "." << s;
      EXPECT_TRUE(j["pairs"][0][f].contains(s)) << f << "." << s;
      EXPECT_TRUE(j["pairs"][0]["solve"][f].contains(s)) << f << "." << s;
    }
  }
  EXPECT_NEAR(j["overall"]["ape_pos_m"]["rmse"].get<double>(),
              j["overall"]["rmse_pos_m"].get<double>(), 1e-12);  // summed in another order
  EXPECT_GT(j["pairs"][0]["rpe_pos_m"]["n"].get<int>(), 5);
}

TEST(ErrorsCsvTest, OneLinePerSampleWithItsError) {
  const SwarmLog log = testing::MakeTruthLog();
  const ReplayResult run = testing::MakeRun(log);
  const auto samples = ScoredSamples(log, run);
  const auto dir = testing::FreshDir("errors");
  std::filesystem::create_directories(dir);
  WriteErrorsCsv(samples, dir / "errors.csv");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1);  // no temporary
  std::ifstream in(dir / "errors.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t,observer,target,stream,err_x_m,err_y_m,err_z_m,err_yaw_deg,err_pos_m");
  size_t rows = 0;
  double sq = 0;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<std::string> f;
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    ASSERT_EQ(f.size(), 9u);
    const Vector4 e = SampleError(samples[rows]);
    EXPECT_EQ(std::stod(f[0]), samples[rows].t);
    EXPECT_EQ(f[3], StreamName(samples[rows].kind));
    EXPECT_EQ(std::stod(f[8]), e.head<3>().norm());
    if (f[3] == "realtime") sq += std::pow(std::stod(f[8]), 2);
    ++rows;
  }
  EXPECT_EQ(rows, samples.size());
  const EvalReport report = Evaluate(log, run);
  EXPECT_NEAR(std::sqrt(sq / report.realtime.n), report.realtime.rmse_pos_m, 1e-12);
  std::filesystem::remove_all(dir);
}

TEST(ScoredSamplesTest, WithoutTruthAreTheInitializedEstimates) {
  const SwarmLog log = testing::MakeTruthLog();
  const ReplayResult run = testing::MakeRun(log);
  const auto all = UnscoredSamples(run);
  for (const ScoredSample& s : all) {
    EXPECT_FALSE(s.truth);
    EXPECT_GE(s.t, 1.0 + s.observer + 0.5 * s.target - 1e-12);
  }
  EXPECT_GT(all.size(), ScoredSamples(log, run).size());  // those past the truth too
  SwarmLog no_truth = log;
  no_truth.groundtruth.clear();
  EXPECT_THROW(ScoredSamples(no_truth, run), std::invalid_argument);
}

}  // namespace
}  // namespace swarmfuse::eval
