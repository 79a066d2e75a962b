#include "apps/run_config.h"

#include <gtest/gtest.h>

#include <string>

namespace swarmfuse::apps {
namespace {

TEST(RunConfigTest, ReadsStackingGatePruningAndInitKeys) {
  const RunConfig c = ParseRunConfig(R"(
estimator:
  stack_measurements: false
  detection_gate_prediction_sigma_m: 0.35
  pruning:
    enabled: true
    max_span_s: 4.5
    max_self_motion_m: 0.25
    range_policy: merge
  init:
    distinct_position_m: 0.7
    distinct_yaw_rad: 0.3
    yaw_free_below_m: 0.4
    height_sigma_m: 0.2
  health:
    lost_gated_fraction: 0.5
    lost_min_gated: 9
)",
                                     "cfg.yaml");
  const EstimatorOptions& o = c.estimator;
  EXPECT_FALSE(o.factors.stack_measurements);
  EXPECT_DOUBLE_EQ(o.factors.detection_gate_prediction_sigma_m, 0.35);
  EXPECT_TRUE(o.pruning.enabled);
  EXPECT_DOUBLE_EQ(o.pruning.max_span_s, 4.5);
  EXPECT_DOUBLE_EQ(o.pruning.max_self_motion_m, 0.25);
  EXPECT_EQ(o.pruning.range_policy, HoverPruningOptions::RangePolicy::kMerge);
  EXPECT_DOUBLE_EQ(o.init.distinct_position_m, 0.7);
  EXPECT_DOUBLE_EQ(o.init.distinct_yaw_rad, 0.3);
  EXPECT_DOUBLE_EQ(o.init.yaw_free_below_m, 0.4);
  EXPECT_DOUBLE_EQ(o.init.height_sigma_m, 0.2);
  EXPECT_DOUBLE_EQ(o.health.lost_gated_fraction, 0.5);
  EXPECT_EQ(o.health.lost_min_gated, 9);
}

TEST(RunConfigTest, DefaultsStackAndThePaperPresetDoesNot) {
  EXPECT_TRUE(ParseRunConfig("{}", "empty.yaml").estimator.factors.stack_measurements);
  EXPECT_FALSE(PresetConfig("paper").estimator.factors.stack_measurements);
}

TEST(RunConfigTest, BadValueNamesFileAndField) {
  try {
    ParseRunConfig("estimator:\n  pruning:\n    range_policy: blend\n", "bad.yaml");
    FAIL() << "no error";
  } catch (const std::exception& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("range_policy"), std::string::npos) << what;
  }
}

TEST(OracleTest, GroundTruthReachesEstimatorsOnlyAsNamedInputs) {
  for (const char* p : {"proposed", "paper", "no_uwb", "no_detection"}) {
    EXPECT_FALSE(PresetConfig(p).oracle.any()) << p;
    EXPECT_TRUE(PresetConfig(p).estimator.init.height_offsets.empty()) << p;
  }
  EXPECT_EQ(OracleLabel(PresetConfig("vio_only").oracle), "start alignments");
  EXPECT_EQ(OracleLabel(PresetConfig("ekf").oracle), "start heights");
  EXPECT_EQ(OracleLabel({}), "–");
  const Oracle none = MakeOracle(SwarmLog{}, {});
  EXPECT_TRUE(none.start_heights.empty() && none.start_alignments.empty());
  RunConfig c = PresetConfig("vio_only");
  c.oracle.start_alignments = false;
  EXPECT_THROW(RunMethod(SwarmLog{}, c), ConfigError) << "VIO only cannot run without its oracle";
  const RunConfig read = ParseRunConfig("oracle:\n  start_heights: true\n", "cfg.yaml");
  EXPECT_EQ(OracleLabel(read.oracle), "start heights");
}

// Found by inspection, then by fuzz_run_config's regressions: a list or
// mapping as a key escaped as yaml-cpp's "bad conversion".
TEST(RunConfigTest, ANonScalarKeyIsAnUnknownFieldWithFileAndLine) {
  try {
    ParseRunConfig("estimator:\n  keyframes:\n    ? {a: 1}\n    : 2\n", "cfg.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("cfg.yaml:3:", 0), 0u) << what;
    EXPECT_NE(what.find("field 'estimator.keyframes.<a mapping>'"), std::string::npos) << what;
    EXPECT_NE(what.find("unknown field"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace swarmfuse::apps
