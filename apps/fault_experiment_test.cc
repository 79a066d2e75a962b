// The fault axis of `swarmfuse experiment` (docs/robustness.md) and the
// files it writes: faults parsed with file/line/field, each fault run beside
// the clean run, failures recorded, and runs.csv/pairs.csv read back.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "apps/experiment.h"
#include "apps/experiment_test_util.h"
#include "apps/fault_config.h"

namespace swarmfuse::apps {
namespace {

namespace fs = std::filesystem;

using test::ParseError;
using test::SourceDir;

TEST(FaultConfigTest, CleanComesFirstAndEntriesAreNamed) {
  const ExperimentConfig c = ParseExperimentConfig(
      "scenarios: [three_drone]\n"
      "faults:\n"
      "  - {loss: 0.3}\n"
      "  - {name: comeback, lost_drone: 2, back_after_s: 20}\n"
      "  - {vio_drone: 1, vio_jump_m: 3, fault_at_s: 10}\n",
      "exp.yaml");
  ASSERT_EQ(c.faults.size(), 4u);
  EXPECT_EQ(c.faults[0].name, "clean");
  EXPECT_FALSE(c.faults[0].options.Any());
  EXPECT_EQ(c.faults[1].name, "loss 30%");
  EXPECT_EQ(c.faults[2].name, "comeback");
  EXPECT_EQ(*c.faults[2].options.lost_drone, 2);
  EXPECT_EQ(c.faults[3].options.vio_jump_m, 3.0);
  const std::vector<ExperimentCell> cells = ExpandGrid(c);
  EXPECT_EQ(cells.size(), 2u * 3 * 4);  // pruning × strategies × faults
  EXPECT_EQ(RunId(c, cells[1]), "three_drone_s1_w50_drop_unpruned_loss_30_");
  const RunConfig rc = CellRunConfig(c, cells[1], false);
  EXPECT_EQ(rc.comm.link.loss_rate, 0.3);
  EXPECT_EQ(CellRunConfig(c, cells[0], false).comm.link.loss_rate, c.base.comm.link.loss_rate);
}

// "file:line:column: field '...': message", with the line and the message
// given (the column is the YAML reader's).
void ExpectError(const std::string& text, const std::string& file_line,
                 const std::string& field_and_message) {
  const std::string e = ParseError(text);
  EXPECT_EQ(e.rfind(file_line + ":", 0), 0u) << e;
  EXPECT_GE(e.size(), field_and_message.size()) << e;
  EXPECT_EQ(e.substr(e.size() - std::min(e.size(), field_and_message.size())), field_and_message)
      << e;
}

TEST(FaultConfigTest, ErrorsNameFileLineAndField) {
  ExpectError("scenarios: [three_drone]\nfaults:\n  - {loss: 2}\n", "exp.yaml:3",
              "field 'faults[0].loss': must be in [0, 1], got 2");
  ExpectError("scenarios: [three_drone]\nfaults:\n  - {lsos: 0.1}\n", "exp.yaml:3",
              "field 'faults[0].lsos': unknown field; did you mean 'faults[0].loss'?");
  EXPECT_NE(ParseError("scenarios: [three_drone]\nfaults:\n  - {crash: 0.1}\n")
                .find("field 'faults[0].crash': unknown field (known: "),
            std::string::npos);
  ExpectError("scenarios: [three_drone]\nfaults:\n  - {back_after_s: 3}\n", "exp.yaml:3",
              "field 'faults[0].back_after_s': needs lost_drone");
  ExpectError("scenarios: [three_drone]\nfaults:\n  - {vio_jump_m: 3}\n", "exp.yaml:3",
              "field 'faults[0]': vio_drone goes with vio_jump_m or vio_reset");
  ExpectError("scenarios: [three_drone]\nfaults:\n  - {name: clean, loss: 0.1}\n", "exp.yaml:3",
              "field 'faults[0]': a second fault named 'clean'");
  ExpectError("scenarios: [three_drone]\nfaults:\n  - {loss: 0.1}\n  - {lost_drone: 7}\n",
              "exp.yaml:4", "field 'faults[1].lost_drone': scenario 'three_drone' has no drone 7");
  EXPECT_NE(ParseError("scenarios: [three_drone]\ncomm: {enabled: false}\nfaults: [{loss: 0.1}]\n")
                .find("turns off"),
            std::string::npos);
}

// A fault run beside its clean run; and a scenario that cannot fly (two
// drones on one spot): its runs are recorded as failed, the others go on.
TEST(FaultExperimentTest, FaultsRunBesideTheCleanRunAndFailuresAreRecorded) {
  const fs::path out = fs::path(::testing::TempDir()) / "swarmfuse_fault_experiment_test";
  fs::remove_all(out);
  fs::create_directories(out);
  std::ofstream(out / "crash.yaml") << "name: crash\ndrones:\n  - {id: 0, start: [0, 0, 1]}\n"
                                       "  - {id: 1, start: [0, 0.1, 1]}\n";
  fs::copy(SourceDir() / "tests/data/short_two_drone.yaml", out / "short.yaml");
  ExperimentConfig c = ParseExperimentConfig(
      "scenarios: [short.yaml, crash.yaml]\n"
      "windows: [10]\npruning: [false]\nstrategies: [schur]\n"
      "faults:\n"
      "  - {name: jump, vio_drone: 1, vio_jump_m: 3}\n",
      "exp.yaml", out);
  ExperimentOptions opts;
  opts.jobs = 1;
  const ExperimentResult r = RunExperiment(c, opts, out / "out");
  ASSERT_EQ(r.rows.size(), 4u);
  EXPECT_EQ(r.errors, 2u);
  const RunRow& clean = r.rows[0];
  const RunRow& jump = r.rows[1];
  EXPECT_EQ(clean.status, "ok");
  EXPECT_EQ(jump.status, "ok");
  EXPECT_TRUE(std::isfinite(jump.realtime.rmse_pos_m));
  EXPECT_EQ(jump.fault_drone, 1);
  EXPECT_FALSE(std::isnan(jump.recovery_s));  // a time, or −1 for never
  EXPECT_NE(r.rows[2].status.find("min_separation"), std::string::npos) << r.rows[2].status;
  EXPECT_TRUE(r.rows[2].Failed());
  const std::string table = FormatFaultTable(r.rows);
  EXPECT_NE(table.find("| short_two_drone | jump | 1 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| crash | jump | 1 |"), std::string::npos) << table;

  // runs.csv and pairs.csv read back as written (what --resume relies on).
  const std::vector<RunRow> back = ReadRunsCsv(out / "out/runs.csv", out / "out/pairs.csv");
  ASSERT_EQ(back.size(), 4u);
  for (size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].run_id, r.rows[i].run_id);
    EXPECT_EQ(back[i].fault, r.rows[i].fault);
    EXPECT_EQ(back[i].pairs.size(), r.rows[i].pairs.size());
    const double a = back[i].realtime.rmse_pos_m, b = r.rows[i].realtime.rmse_pos_m;
    EXPECT_TRUE(a == b || (std::isnan(a) && std::isnan(b))) << a << " " << b;
  }
  fs::remove_all(out);
}

TEST(FaultExperimentTest, ResumeKeepsFinishedRunsAndRefusesAnotherConfig) {
  ExperimentConfig c = LoadExperimentConfig(SourceDir() / "tests/data/experiment_small.yaml");
  c.pruning = {false};
  c.strategies = {marginalization::MarginalizationStrategy::kDrop};
  const fs::path out = fs::path(::testing::TempDir()) / "swarmfuse_resume_test";
  fs::remove_all(out);
  ExperimentOptions opts;
  opts.jobs = 1;
  const ExperimentResult first = RunExperiment(c, opts, out, "config A\n");
  ASSERT_EQ(first.rows.size(), 1u);
  opts.resume = true;
  const ExperimentResult again = RunExperiment(c, opts, out, "config A\n");
  EXPECT_EQ(again.resumed, 1u);
  EXPECT_EQ(again.rows[0].wall_s, first.rows[0].wall_s);  // kept, not rerun
  EXPECT_THROW(RunExperiment(c, opts, out, "config B\n"), ConfigError);
  fs::remove_all(out);
}

}  // namespace
}  // namespace swarmfuse::apps
