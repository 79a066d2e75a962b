#include "apps/experiment.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "apps/experiment_test_util.h"

namespace swarmfuse::apps {
namespace test {

std::filesystem::path SourceDir() {
  const char* dir = std::getenv("SWARMFUSE_SOURCE_DIR");
  return dir ? std::filesystem::path(dir) : std::filesystem::current_path();
}

std::string ParseError(const std::string& yaml) {
  try {
    ParseExperimentConfig(yaml, "exp.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace test

namespace {

using test::ParseError;
using test::SourceDir;

namespace fs = std::filesystem;
using marginalization::MarginalizationStrategy;

// Found by fuzz_experiment_config: a name too long for the file system threw
// std::filesystem_error from the existence check.
TEST(ExperimentConfigTest, AScenarioNameTooLongForAPathIsAnError) {
  const std::string e = ParseError("scenarios: [" + std::string(300, 'x') + ".yaml]\n");
  EXPECT_EQ(e.rfind("exp.yaml:1:", 0), 0u) << e;
  EXPECT_NE(e.find("is neither a built-in scenario"), std::string::npos) << e;
  EXPECT_NE(e.find("File name too long"), std::string::npos) << e;
}

TEST(ExperimentConfigTest, DefaultsForOmittedAxes) {
  const ExperimentConfig c = ParseExperimentConfig("scenarios: [three_drone]\n", "exp.yaml");
  ASSERT_EQ(c.scenarios.size(), 1u);
  EXPECT_EQ(c.scenarios[0].name, "three_drone");
  EXPECT_EQ(c.seeds, std::vector<uint64_t>{1});
  EXPECT_EQ(c.windows, std::vector<int>{EstimatorOptions{}.keyframes.window_size});
  EXPECT_EQ(c.pruning, (std::vector<bool>{false, true}));
  EXPECT_EQ(c.strategies.size(), 3u);
}

TEST(ExperimentConfigTest, DocumentedConfigsLoad) {
  // The experiment files in docs/ are what users copy: they must parse, and
  // expand to the run counts their comments promise.
  const std::map<std::string, size_t> runs = {
      {"experiment.example.yaml", 54}, {"experiment.pruning.yaml", 108}, {"robustness.yaml", 54}};
  for (const auto& [file, n] : runs) {
    SCOPED_TRACE(file);
    const ExperimentConfig c = LoadExperimentConfig(SourceDir() / "docs" / file);
    EXPECT_EQ(ExpandGrid(c).size(), n);
  }
}

TEST(ExperimentConfigTest, ReadsAxesAndBaseOptions) {
  const ExperimentConfig c = ParseExperimentConfig(
      "scenarios: [two_drone_aggressive]\n"
      "seeds: [3, 4]\n"
      "windows: 20\n"  // a scalar is a one-value axis
      "pruning: [true]\n"
      "strategies: [schur_fej, drop]\n"
      "estimator:\n"
      "  uwb_sigma_m: 0.2\n"
      "  keyframes: {td0_m: 0.5}\n"
      "comm: {loss_rate: 0.1}\n"
      "settle_s: 2\n",
      "exp.yaml");
  EXPECT_EQ(c.seeds, (std::vector<uint64_t>{3, 4}));
  EXPECT_EQ(c.windows, std::vector<int>{20});
  EXPECT_EQ(c.pruning, std::vector<bool>{true});
  EXPECT_EQ(c.strategies, (std::vector<MarginalizationStrategy>{MarginalizationStrategy::kSchurFej,
                                                                MarginalizationStrategy::kDrop}));
  EXPECT_DOUBLE_EQ(c.base.estimator.factors.uwb_sigma_m, 0.2);
  EXPECT_DOUBLE_EQ(c.base.estimator.keyframes.td0_m, 0.5);
  EXPECT_DOUBLE_EQ(c.base.comm.link.loss_rate, 0.1);
  EXPECT_DOUBLE_EQ(c.eval.settle_s, 2.0);
}

TEST(ExperimentConfigTest, PresetOrCommWithoutEstimatorBlock) {
  const ExperimentConfig c = ParseExperimentConfig(
      "scenarios: [three_drone]\npreset: paper\ncomm: {enabled: false}\n", "exp.yaml");
  EXPECT_EQ(c.base.method, "paper");
  EXPECT_FALSE(c.base.use_comm_model);
  EXPECT_EQ(c.strategies.size(), 3u);
  const ExperimentConfig flow = ParseExperimentConfig(
      "{scenarios: [three_drone], comm: {enabled: false}, windows: [12]}\n", "exp.yaml");
  EXPECT_FALSE(flow.base.use_comm_model);
  EXPECT_EQ(flow.windows, std::vector<int>{12});
}

TEST(ExperimentConfigTest, UnknownTopLevelFieldNamesFileLineAndField) {
  const std::string e = ParseError("scenarios: [three_drone]\nwindos: [10]\n");
  EXPECT_NE(e.find("exp.yaml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("field 'windos': unknown field"), std::string::npos) << e;
}

TEST(ExperimentConfigTest, OracleInputsAreRefused) {
  const std::string e = ParseError("scenarios: [three_drone]\noracle:\n  start_heights: true\n");
  EXPECT_NE(e.find("exp.yaml:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("no ground truth"), std::string::npos) << e;
}

TEST(ExperimentConfigTest, UnknownEstimatorFieldKeepsTheFilesLineNumber) {
  const std::string e = ParseError(
      "scenarios: [three_drone]\n"
      "seeds: [1]\n"
      "estimator:\n"
      "  keyframes:\n"
      "    td0: 0.3\n"
      "windows: [10]\n");
  EXPECT_NE(e.find("exp.yaml:5:"), std::string::npos) << e;
  EXPECT_NE(e.find("estimator.keyframes.td0"), std::string::npos) << e;
}

TEST(ExperimentConfigTest, WrongTypesNameFileLineAndField) {
  struct Case {
    std::string yaml, where, field;
  };
  const Case cases[] = {
      {"scenarios: [three_drone]\nseeds: [1, abc]\n", "exp.yaml:2:", "seeds[1]"},
      {"scenarios: [three_drone]\nwindows: [10, ten]\n", "exp.yaml:2:", "windows[1]"},
      {"scenarios: [three_drone]\nwindows: [1]\n", "exp.yaml:2:", "windows[0]"},
      {"scenarios: [three_drone]\npruning: [maybe]\n", "exp.yaml:2:", "pruning[0]"},
      {"scenarios: [three_drone]\nstrategies: [drop, shur]\n", "exp.yaml:2:", "strategies[1]"},
      {"scenarios: [three_drone]\nseeds: {a: 1}\n", "exp.yaml:2:", "seeds"},
      {"scenarios: [three_drone]\nseeds: [1, 1]\n", "exp.yaml:2:", "listed twice"},
      {"scenarios: [three_drone]\nestimator:\n  uwb_sigma_m: wide\n",
       "exp.yaml:3:", "estimator.uwb_sigma_m"},
      {"scenarios: [no_such_scenario]\n", "exp.yaml:1:", "scenarios[0]"},
      {"scenarios: [three_drone]\nestimator:\n  keyframes: {window_size: 10}\n",
       "exp.yaml:3:", "'windows'"},
      {"scenarios: [three_drone]\npreset: fast\n", "exp.yaml:2:", "preset"},
      {"scenarios: [three_drone]\npreset: ekf\n", "exp.yaml:2:", "no sliding window"},
      {"seeds: [1]\n", "exp.yaml:1:", "scenarios"},
      {"scenarios: [three_drone\n", "exp.yaml:", "invalid YAML"},
  };
  for (const Case& c : cases) {
    const std::string e = ParseError(c.yaml);
    EXPECT_NE(e.find(c.where), std::string::npos) << c.yaml << " → " << e;
    EXPECT_NE(e.find(c.field), std::string::npos) << c.yaml << " → " << e;
  }
}

TEST(ExperimentConfigTest, ResolvesScenarioFilesAgainstTheExperimentFile) {
  const ExperimentConfig c = LoadExperimentConfig(SourceDir() / "tests/data/experiment_small.yaml");
  ASSERT_EQ(c.scenarios.size(), 1u);
  EXPECT_EQ(c.scenarios[0].name, "short_two_drone");
  EXPECT_TRUE(fs::exists(c.scenarios[0].source)) << c.scenarios[0].source;
}

TEST(ExperimentGridTest, ExpandsEveryCombinationGroupedByLog) {
  const ExperimentConfig c = ParseExperimentConfig(
      "scenarios: [two_drone_aggressive, three_drone]\n"
      "seeds: [1, 2]\n"
      "windows: [10, 20, 100]\n"
      "pruning: [false, true]\n"
      "strategies: [drop, schur, schur_fej]\n",
      "exp.yaml");
  const std::vector<ExperimentCell> cells = ExpandGrid(c);
  ASSERT_EQ(cells.size(), 2u * 2 * 3 * 2 * 3);
  std::set<std::string> ids;
  for (const auto& cell : cells) ids.insert(RunId(c, cell));
  EXPECT_EQ(ids.size(), cells.size());
  // Cells of one (scenario, seed) are contiguous, so each log is shared.
  std::set<std::pair<size_t, uint64_t>> finished;
  for (size_t i = 1; i < cells.size(); ++i) {
    const auto prev = std::make_pair(cells[i - 1].scenario, cells[i - 1].seed);
    const auto cur = std::make_pair(cells[i].scenario, cells[i].seed);
    if (prev != cur) {
      finished.insert(prev);
      EXPECT_FALSE(finished.count(cur));
    }
  }
  EXPECT_EQ(RunId(c, cells.front()), "two_drone_aggressive_s1_w10_drop_unpruned");

  const RunConfig rc = CellRunConfig(c, cells.back(), /*single_threaded=*/true);
  EXPECT_EQ(rc.estimator.keyframes.window_size, 100);
  EXPECT_TRUE(rc.estimator.pruning.enabled);
  EXPECT_EQ(rc.estimator.marginalization.strategy, MarginalizationStrategy::kSchurFej);
  EXPECT_EQ(rc.threads, 1);
  EXPECT_EQ(rc.estimator.solver.num_threads, 1);
  const RunConfig multi = CellRunConfig(c, cells.back(), /*single_threaded=*/false);
  EXPECT_EQ(multi.threads, c.base.threads);
}

TEST(ExperimentSummaryTest, ReportsThePruningEffect) {
  RunRow off;
  off.scenario = "s";
  off.window = 100;
  off.strategy = "schur";
  off.realtime.rmse_pos_m = 0.10;
  off.solve_ms_median = 6.0;
  off.residuals = off.residuals_before_pruning = 1000;
  off.variables = off.variables_before_pruning = 500;
  RunRow on = off;
  on.pruning = true;
  on.realtime.rmse_pos_m = 0.105;
  on.solve_ms_median = 2.0;
  on.residuals = 400;
  on.variables = 250;
  const std::string md = FormatSummaryMarkdown({off, on});
  EXPECT_NE(md.find("| s | 100 | schur | 60.0% | 50.0% | 3.00× | +5.0% |"), std::string::npos)
      << md;
  EXPECT_EQ(md.find("Speed-ups here are rough"), std::string::npos);
  EXPECT_NE(FormatSummaryMarkdown({off, on}, 2).find("Speed-ups here are rough"),
            std::string::npos);
}

TEST(ExperimentRunTest, TinyRunWritesAFiniteRow) {
  ExperimentConfig c = LoadExperimentConfig(SourceDir() / "tests/data/experiment_small.yaml");
  c.seeds = {c.seeds.front()};
  c.windows = {10};
  c.pruning = {true};
  c.strategies = {MarginalizationStrategy::kSchur};
  const fs::path out = fs::path(::testing::TempDir()) / "swarmfuse_experiment_test";
  fs::remove_all(out);
  ExperimentOptions opts;
  opts.jobs = 1;
  const ExperimentResult r = RunExperiment(c, opts, out, "# test\n");
  ASSERT_EQ(r.rows.size(), 1u);
  const RunRow& row = r.rows[0];
  EXPECT_TRUE(std::isfinite(row.realtime.rmse_pos_m));
  EXPECT_TRUE(std::isfinite(row.solve.rmse_pos_m));
  EXPECT_GT(row.solves, 0u);
  EXPECT_LE(row.residuals, row.residuals_before_pruning);
  EXPECT_LE(row.keyframes, 10);

  std::ifstream csv(out / "runs.csv");
  std::string header, line, extra;
  ASSERT_TRUE(std::getline(csv, header));
  ASSERT_TRUE(std::getline(csv, line));
  EXPECT_FALSE(std::getline(csv, extra));
  EXPECT_EQ(header.rfind("run_id,scenario,seed,strategy,pruning,window,", 0), 0u) << header;
  EXPECT_NE(header.find(",rmse_pos_m,"), std::string::npos);
  EXPECT_EQ(line.rfind("short_two_drone_s", 0), 0u) << line;
  EXPECT_TRUE(fs::exists(out / "summary.md"));
  EXPECT_TRUE(fs::exists(out / "experiment.yaml"));
  const fs::path ts = out / "timeseries" / (row.run_id + ".csv");
  ASSERT_TRUE(fs::exists(ts));
  std::ifstream tsf(ts);
  std::getline(tsf, header);
  EXPECT_EQ(header, "t,observer,target,err_pos_m,err_yaw_deg");
  int n = 0;
  while (std::getline(tsf, line)) ++n;
  EXPECT_GT(n, 10);
  fs::remove_all(out);
}

}  // namespace
}  // namespace swarmfuse::apps
