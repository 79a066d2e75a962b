// The frontend in the loop, end to end: rendered images → the frontend's
// anonymous tracked detections → the estimators' ID matching → estimates
// within the accuracy bar (docs/frontend.md, "In the loop").
#include <gtest/gtest.h>

#include <algorithm>

#include "apps/frontend_detections.h"
#include "apps/run_config.h"
#include "eval/labels.h"
#include "eval/metrics.h"
#include "sim/scenario.h"

namespace swarmfuse::apps {
namespace {

// Seed 31: not a training (101–104, 201–204, 600–699) or tuning (50–58) seed.
constexpr uint64_t kSeed = 31;

TEST(FrontendLoopTest, AnonymousFrontendDetectionsGiveEstimatesWithinTheBar) {
  sim::Scenario scenario = sim::LoadScenario("two_drone_aggressive");
  scenario.sensors.detection.source = sim::DetectionSource::kFrontend;
  FrontendSimStats stats;
  const SwarmLog log = SimulateScenarioLog(scenario, kSeed, {}, {}, &stats);
  ASSERT_GT(log.detections.size(), 1000u);
  ASSERT_EQ(log.detection_truth.size(), log.detections.size());
  for (const Detection& d : log.detections) {
    ASSERT_EQ(d.target, kAnonymousDrone) << "the frontend cannot tell drones apart";
    ASSERT_NE(d.track_id, kNoTrack);
  }
  EXPECT_GT(stats.clutter, 0u) << "the rendered rooms have drone-like clutter";

  const eval::ReplayResult r = RunMethod(log, PresetConfig("proposed"));
  const eval::EvalReport report = eval::Evaluate(log, r);
  EXPECT_EQ(report.uninitialized_pairs, 0);
  EXPECT_LT(report.init_time_s, 10.0);
  EXPECT_LE(report.realtime.rmse_x_m, 0.05);
  EXPECT_LE(report.realtime.rmse_y_m, 0.05);
  EXPECT_LE(report.realtime.rmse_z_m, 0.05);
  EXPECT_LE(report.realtime.rmse_yaw_deg, 2.0);

  // Labels are scored against the renderer's truth; boxes of no drone that
  // match no drone are refused, and counted.
  const eval::LabelScore labels = eval::ScoreLabels(r.detection_labels, log.detection_truth);
  EXPECT_GT(labels.labelled, 1000u);
  EXPECT_LE(labels.wrong_rate(), 0.01);
  EXPECT_GT(labels.refused_clutter, 0u);
}

TEST(FrontendLoopTest, TrueLabelsOracleLabelsEveryDetectionAndDropsClutter) {
  sim::Scenario scenario = sim::LoadScenario("two_drone_aggressive");
  scenario.sensors.detection.source = sim::DetectionSource::kFrontend;
  SwarmLog log = SimulateScenarioLog(scenario, kSeed);
  const size_t clutter =
      std::count_if(log.detection_truth.begin(), log.detection_truth.end(),
                    [](const DetectionTruth& t) { return t.drone == kAnonymousDrone; });
  const size_t n = log.detections.size();
  ApplyTrueLabels(&log);
  EXPECT_EQ(log.detections.size(), n - clutter);
  for (const Detection& d : log.detections) EXPECT_NE(d.target, kAnonymousDrone);
  SwarmLog no_truth = log;
  no_truth.detection_truth.clear();
  no_truth.detections[0].target = kAnonymousDrone;
  EXPECT_THROW(ApplyTrueLabels(&no_truth), ConfigError);
}

}  // namespace
}  // namespace swarmfuse::apps
