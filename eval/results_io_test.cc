#include "eval/results_io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "io/log_error.h"

namespace swarmfuse::eval {
namespace {
namespace fs = std::filesystem;

RelativeEstimate Estimate(Time t, RelativeEstimate::Kind kind) {
  RelativeEstimate e;
  e.t = t;
  e.observer = 2;
  e.target = 0;
  e.pose = Pose4(1.0, -2.0, 0.5, 0.25);
  e.kind = kind;
  return e;
}

// What a node appends as it runs reads back like `swarmfuse run`'s files,
// after every Append: a process killed between two leaves valid files.
TEST(ResultsAppenderTest, AppendedResultsReadBackAfterEveryAppend) {
  const fs::path dir =
      fs::temp_directory_path() / ("swarmfuse_appender_" + std::to_string(getpid()));
  fs::remove_all(dir);
  ResultsAppender out(dir, 2);
  out.Append({Estimate(1.0, RelativeEstimate::Kind::kPrediction)}, {}, {});
  EXPECT_EQ(ReadResults(dir, ResultsCompleteness::kPartial).estimates.size(), 1u);
  SolveStats s;
  s.t = 1.5;
  s.observer = 2;
  s.solve_ms = 3.5;
  InitEvent i;
  i.t = 1.5;
  i.observer = 2;
  i.target = 0;
  out.Append({Estimate(1.5, RelativeEstimate::Kind::kSolve)}, {s}, {i});
  const ReplayResult r = ReadResults(dir, ResultsCompleteness::kPartial);
  ASSERT_EQ(r.estimates.size(), 2u);
  EXPECT_EQ(r.estimates[1].kind, RelativeEstimate::Kind::kSolve);
  EXPECT_NEAR(r.estimates[1].pose.yaw(), 0.25, 1e-12);
  ASSERT_EQ(r.solves.size(), 1u);
  EXPECT_DOUBLE_EQ(r.solves[0].solve_ms, 3.5);
  ASSERT_EQ(r.init_events.size(), 1u);
  // Without run.json they are not a complete run.
  EXPECT_THROW(ReadResults(dir), io::LogError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace swarmfuse::eval
