#include "eval/labels.h"

#include <gtest/gtest.h>

namespace swarmfuse::eval {
namespace {

DetectionLabel Label(Time t, int track, DroneId label) { return {0, t, 0, track, label, false}; }

TEST(ScoreLabelsTest, CountsWrongLabelsRefusalsAndClutterAgainstTheTruth) {
  const std::vector<DetectionTruth> truth = {
      {0.0, 0, 1, 1},
      {0.05, 0, 1, 1},
      {0.1, 0, 1, 1},
      {0.15, 0, 1, 1},  // track 1: drone 1
      {0.0, 0, 2, kAnonymousDrone},
      {0.05, 0, 2, kAnonymousDrone},  // track 2: clutter
  };
  const std::vector<DetectionLabel> labels = {Label(0.0, 1, 1), Label(0.05, 1, 2),
                                              Label(0.1, 1, 2), Label(0.15, 1, 1),
                                              Label(0.0, 2, 3), Label(0.05, 2, kAnonymousDrone),
                                              Label(9.0, 1, 1)};
  const LabelScore s = ScoreLabels(labels, truth);
  EXPECT_EQ(s.labelled, 4u);
  EXPECT_EQ(s.wrong, 2u);
  EXPECT_DOUBLE_EQ(s.wrong_rate(), 0.5);
  EXPECT_EQ(s.clutter_labelled, 1u);
  EXPECT_EQ(s.refused_clutter, 1u);
  EXPECT_EQ(s.without_truth, 1u) << "no truth row at t = 9";
  EXPECT_EQ(s.wrong_episodes, 1u);
  EXPECT_EQ(s.corrected_episodes, 1u);
  ASSERT_EQ(s.correction_s.size(), 1u);
  EXPECT_NEAR(s.correction_s[0], 0.1, 1e-12) << "wrong from 0.05 s, right again at 0.15 s";
  EXPECT_EQ(ScoreLabels(labels, truth, 0.1).wrong, 1u) << "from_t skips earlier labels";
}

}  // namespace
}  // namespace swarmfuse::eval
