#include "eval/results_io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <string>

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
  HealthEvent h;
  h.t = 1.5;
  h.observer = 2;
  h.drone = 1;
  h.kind = "vio_jump";
  h.value = 3.0;
  h.message = "drone 1's VIO jumped 3 m, \"re-initialized\"";
  out.Append({Estimate(1.5, RelativeEstimate::Kind::kSolve)}, {s}, {i}, {h});
  const ReplayResult r = ReadResults(dir, ResultsCompleteness::kPartial);
  ASSERT_EQ(r.estimates.size(), 2u);
  EXPECT_EQ(r.estimates[1].kind, RelativeEstimate::Kind::kSolve);
  EXPECT_NEAR(r.estimates[1].pose.yaw(), 0.25, 1e-12);
  ASSERT_EQ(r.solves.size(), 1u);
  EXPECT_DOUBLE_EQ(r.solves[0].solve_ms, 3.5);
  ASSERT_EQ(r.init_events.size(), 1u);
  // The message is one field: its commas and quotes are replaced.
  ASSERT_EQ(r.health_events.size(), 1u);
  EXPECT_EQ(r.health_events[0].kind, "vio_jump");
  EXPECT_EQ(r.health_events[0].drone, 1);
  EXPECT_DOUBLE_EQ(r.health_events[0].value, 3.0);
  EXPECT_EQ(r.health_events[0].message, "drone 1's VIO jumped 3 m; 're-initialized'");
  // Without run.json they are not a complete run.
  EXPECT_THROW(ReadResults(dir), io::LogError);
  fs::remove_all(dir);
}

// Covariances go out as ten columns (the upper triangle) and come back
// exactly; rows without one (predictions) leave them empty; a row with only
// some of them is an error naming the file and line.
TEST(ResultsIoTest, CovariancesRoundTrip) {
  const fs::path dir = fs::temp_directory_path() / ("swarmfuse_cov_" + std::to_string(getpid()));
  fs::remove_all(dir);
  ReplayResult r;
  r.estimates = {Estimate(1.0, RelativeEstimate::Kind::kPrediction),
                 Estimate(1.5, RelativeEstimate::Kind::kSolve)};
  Matrix4 c;
  c << 4, 1, 0.5, 0.1, 1, 3, 0.2, 0.3, 0.5, 0.2, 2, 0.4, 0.1, 0.3, 0.4, 1e-3;
  r.estimates[1].covariance = c * (1.0 / 3.0);
  WriteResults(r, "swarmfuse", dir);
  const ReplayResult back = ReadResults(dir);
  ASSERT_EQ(back.estimates.size(), 2u);
  EXPECT_FALSE(back.estimates[0].covariance.has_value());
  ASSERT_TRUE(back.estimates[1].covariance.has_value());
  EXPECT_EQ(*back.estimates[1].covariance, *r.estimates[1].covariance);
  // Without covariances the file keeps its nine columns.
  r.estimates[1].covariance.reset();
  WriteResults(r, "swarmfuse", dir);
  std::ifstream plain(dir / "estimates_2.csv");
  std::string header;
  std::getline(plain, header);
  EXPECT_EQ(header, "t,observer,target,x,y,z,yaw,kind,z_ambiguous");
  // Half a covariance.
  std::ofstream(dir / "estimates_2.csv")
      << "t,observer,target,x,y,z,yaw,kind,cov_xx,cov_xy,cov_xz,cov_xyaw,cov_yy,cov_yz,cov_yyaw,"
         "cov_zz,cov_zyaw,cov_yawyaw\n"
      << "1.5,2,0,1,2,3,0,solve,1,0,0,0,1,,0,1,0,1\n";
  try {
    ReadResults(dir);
    FAIL() << "half a covariance was read";
  } catch (const io::LogError& e) {
    EXPECT_EQ(e.issue().line, 2) << e.what();
    EXPECT_NE(std::string(e.what()).find("covariance entry is missing"), std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

// The z-ambiguous flag goes out as 0/1 and comes back; files written before
// the column existed read as unflagged; any other value names file and line.
TEST(ResultsIoTest, ZAmbiguousFlagRoundTrips) {
  const fs::path dir = fs::temp_directory_path() / ("swarmfuse_zamb_" + std::to_string(getpid()));
  fs::remove_all(dir);
  ReplayResult r;
  r.estimates = {Estimate(1.0, RelativeEstimate::Kind::kPrediction),
                 Estimate(1.5, RelativeEstimate::Kind::kSolve)};
  r.estimates[0].z_ambiguous = true;
  WriteResults(r, "swarmfuse", dir);
  const ReplayResult back = ReadResults(dir);
  ASSERT_EQ(back.estimates.size(), 2u);
  EXPECT_TRUE(back.estimates[0].z_ambiguous);
  EXPECT_FALSE(back.estimates[1].z_ambiguous);
  std::ofstream(dir / "estimates_2.csv") << "t,observer,target,x,y,z,yaw,kind\n"
                                         << "1.5,2,0,1,2,3,0,solve\n";
  const ReplayResult old = ReadResults(dir);
  ASSERT_EQ(old.estimates.size(), 1u);
  EXPECT_FALSE(old.estimates[0].z_ambiguous);
  std::ofstream(dir / "estimates_2.csv") << "t,observer,target,x,y,z,yaw,kind,z_ambiguous\n"
                                         << "1.5,2,0,1,2,3,0,solve,2\n";
  try {
    ReadResults(dir);
    FAIL() << "z_ambiguous 2 was read";
  } catch (const io::LogError& e) {
    EXPECT_EQ(e.issue().line, 2) << e.what();
    EXPECT_NE(std::string(e.what()).find("expected 0 or 1"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace swarmfuse::eval
