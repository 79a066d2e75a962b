#include "apps/options_table.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "apps/run_config.h"

namespace swarmfuse::apps {
namespace {

const char* const kPresets[] = {"proposed", "paper", "no_uwb", "no_detection", "vio_only", "ekf"};

std::string ErrorOf(const std::string& yaml) {
  try {
    ParseRunConfig(yaml, "cfg.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(OptionsTableTest, EveryPresetIsValidAndReadsBackFromItsYaml) {
  for (const char* p : kPresets) {
    const RunConfig c = PresetConfig(p);
    EXPECT_NO_THROW(ValidateOptions(c)) << p;
    const std::string yaml = OptionsYaml(c);
    // Read over the other extreme, so that every value must come from the text.
    const RunConfig back = ParseRunConfig(yaml, "printed.yaml", PresetConfig("paper"));
    EXPECT_EQ(OptionsYaml(back), yaml) << p;
  }
}

TEST(OptionsTableTest, EachOptionIsDeclaredOnceAndDocumented) {
  std::set<std::string> paths;
  for (const Option& o : RunConfigOptions()) {
    EXPECT_TRUE(paths.insert(o.path).second) << o.path << " declared twice";
    EXPECT_FALSE(o.doc.empty()) << o.path;
    EXPECT_FALSE(o.valid.empty()) << o.path;
  }
}

TEST(OptionsTableTest, OutOfRangeValuesNameFileLineAndField) {
  EXPECT_EQ(ErrorOf("estimator:\n  keyframes:\n    td0_m: -1\n"),
            "cfg.yaml:3:12: field 'estimator.keyframes.td0_m': must be > 0, got -1");
  EXPECT_EQ(ErrorOf("comm:\n  loss_rate: 1.5\n"),
            "cfg.yaml:2:14: field 'comm.loss_rate': must be [0, 1], got 1.5");
  EXPECT_NE(ErrorOf("estimator:\n  solver:\n    max_iterations: 0\n").find("≥ 1"),
            std::string::npos);
}

TEST(OptionsTableTest, DeadAndMovedOptionsAreUnknownFields) {
  EXPECT_NE(ErrorOf("estimator:\n  prediction_rate_hz: 50\n").find("unknown field"),
            std::string::npos)
      << "dead: the prediction runs at prediction_hz";
  EXPECT_NE(ErrorOf("estimator:\n  init:\n    reinit_solves: 2\n").find("unknown field"),
            std::string::npos)
      << "moved to estimator.health";
  const RunConfig c = ParseRunConfig("estimator:\n  health:\n    reinit_solves: 2\n", "cfg.yaml");
  EXPECT_EQ(c.estimator.health.reinit_solves, 2);
}

TEST(OptionsTableTest, HeightOffsetsLoad) {
  const RunConfig c =
      ParseRunConfig("estimator:\n  init:\n    height_offsets: {0: 0.0, 3: 1.25}\n", "cfg.yaml");
  const std::map<DroneId, double> expected = {{0, 0.0}, {3, 1.25}};
  EXPECT_EQ(c.estimator.init.height_offsets, expected);
  EXPECT_NE(ErrorOf("estimator:\n  init:\n    height_offsets: [1, 2]\n").find("height_offsets"),
            std::string::npos);
}

TEST(OptionsTableTest, EveryDocRowHasFourCells) {
  std::istringstream doc(OptionsMarkdown());
  for (std::string line; std::getline(doc, line);) {
    if (line.rfind("| `", 0) != 0 || line.find("| preset |") != std::string::npos) continue;
    int cells = 0;
    for (size_t i = 1; i < line.size(); ++i) cells += line[i] == '|' && line[i - 1] != '\\';
    if (line.find("` | `") == std::string::npos) continue;  // the presets table
    EXPECT_EQ(cells, 4) << line;
  }
}

TEST(OptionsTableTest, CommittedDocIsTheGeneratedOne) {
  const char* dir = std::getenv("SWARMFUSE_SOURCE_DIR");
  const std::string path = std::string(dir ? dir : ".") + "/docs/estimator-config.md";
  std::ifstream in(path);
  ASSERT_TRUE(in) << "cannot open " << path;
  std::stringstream committed;
  committed << in.rdbuf();
  EXPECT_TRUE(committed.str() == OptionsMarkdown())
      << path << " is out of date; regenerate it with\n"
      << "  build/apps/swarmfuse config --markdown > docs/estimator-config.md";
}

}  // namespace
}  // namespace swarmfuse::apps
