// The frontend in the loop, end to end: rendered images → the frontend's
// anonymous tracked detections → the estimators' ID matching → estimates
// within the accuracy bar (docs/frontend.md, "In the loop").
#include <gtest/gtest.h>

#include <algorithm>

#include "apps/frontend_loop_util.h"
#include "apps/run_config.h"
#include "eval/labels.h"
#include "eval/metrics.h"

namespace swarmfuse::apps {
namespace {

TEST(FrontendLoopTest, AnonymousFrontendDetectionsGiveEstimatesWithinTheBar) {
  FrontendSimStats stats;
  const SwarmLog log = FrontendLog("two_drone_aggressive", &stats);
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
  SwarmLog log = FrontendLog("two_drone_aggressive");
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
