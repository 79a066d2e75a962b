// Five identical drones with the frontend in the loop: the ID matching's
// wrong-label rate on five_drone_formation (issue #13, ≤ 1%). Its accuracy
// is printed, not checked: it is measured by `swarmfuse eval` on fresh seeds
// (docs/frontend-in-the-loop.md). About a minute of rendering, so it
// carries the label `long` and the sanitizer pass skips it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "apps/frontend_loop_util.h"
#include "apps/run_config.h"
#include "eval/labels.h"
#include "eval/metrics.h"

namespace swarmfuse::apps {
namespace {

TEST(FrontendFiveDroneTest, WrongLabelRateAfterInitializationIsAtMostOnePercent) {
  const SwarmLog log = FrontendLog("five_drone_formation");
  ASSERT_GT(log.detections.size(), 10000u);

  const eval::ReplayResult r = RunMethod(log, PresetConfig("proposed"));
  const eval::EvalReport report = eval::Evaluate(log, r);
  EXPECT_EQ(report.uninitialized_pairs, 0);
  std::printf("RMSE %.3f / %.3f / %.3f m, %.2f°; init %.1f s\n", report.realtime.rmse_x_m,
              report.realtime.rmse_y_m, report.realtime.rmse_z_m, report.realtime.rmse_yaw_deg,
              report.init_time_s);

  // Labels exist only from each observer's initialization on.
  const eval::LabelScore labels = eval::ScoreLabels(r.detection_labels, log.detection_truth);
  std::printf("%s", eval::FormatLabelScore(labels).c_str());
  // Each detection is labelled once, by its observer (the labelled
  // broadcast): most of the boxes of drones get a label.
  const size_t of_drones =
      std::count_if(log.detection_truth.begin(), log.detection_truth.end(),
                    [](const DetectionTruth& t) { return t.drone != kAnonymousDrone; });
  std::printf("%zu of %zu boxes of drones labelled\n", labels.labelled, of_drones);
  EXPECT_GT(labels.labelled, 0.8 * of_drones);
  EXPECT_LE(labels.wrong_rate(), 0.01);
}

}  // namespace
}  // namespace swarmfuse::apps
