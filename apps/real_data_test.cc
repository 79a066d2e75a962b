// The proposed configuration on a real recording, end to end (skips without
// ../shared/datasets): what the importers' tests cannot show on their own.
#include <gtest/gtest.h>

#include <algorithm>

#include "apps/run_config.h"
#include "eval/metrics.h"
#include "eval/samples.h"
#include "io/importers/miluv_importer.h"
#include "io/importers/testing_data.h"

namespace swarmfuse::apps {
namespace {

// MiLUV's anchor node is placed by every drone, estimated and not scored,
// and it pays: drift seed 1 is 0.278 m without the anchors and 0.210 m with
// them (docs/datasets.md). Replay is deterministic, so the bound is exact.
TEST(RealDataTest, MiluvAnchorNodeIsPlacedByEveryDroneAndNotScored) {
  SWARMFUSE_REQUIRE_DATASET(src, "miluv/cirObstacles_3_random_0");
  importers::MiluvOptions o;
  o.src = src;
  const SwarmLog log = importers::ImportMiluv(o).log;
  ASSERT_EQ(log.meta.anchors, (std::vector<DroneId>{importers::kMiluvAnchorNode}));
  const eval::ReplayResult run = RunMethod(log, PresetConfig("proposed"));
  for (DroneId k : log.meta.drones) {
    EXPECT_TRUE(std::any_of(run.init_events.begin(), run.init_events.end(),
                            [&](const InitEvent& e) {
                              return e.observer == k && e.target == importers::kMiluvAnchorNode;
                            }))
        << "drone " << k << " never placed the anchors";
  }
  EXPECT_TRUE(std::any_of(run.estimates.begin(), run.estimates.end(),
                          [](const auto& e) { return e.target == importers::kMiluvAnchorNode; }));
  const auto samples = eval::ScoredSamples(log, run);
  ASSERT_FALSE(samples.empty());
  for (const auto& s : samples) ASSERT_NE(s.target, importers::kMiluvAnchorNode);
  const eval::EvalReport report = eval::Evaluate(log, run);
  EXPECT_EQ(report.pairs.size(), 6u);
  EXPECT_LT(report.realtime.rmse_pos_m, 0.25);
}

}  // namespace
}  // namespace swarmfuse::apps
