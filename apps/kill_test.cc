// No data lost (docs/robustness.md): the CLI is started, killed with SIGKILL
// at many moments, and what it leaves must never look complete unless it is.
// Then an interrupted experiment resumes without redoing its finished runs.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "apps/experiment.h"
#include "eval/results_io.h"
#include "io/csv_reader.h"
#include "io/log_reader.h"

extern char** environ;

namespace swarmfuse::apps {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

fs::path SourceDir() {
  const char* dir = std::getenv("SWARMFUSE_SOURCE_DIR");
  return dir ? fs::path(dir) : fs::current_path();
}

fs::path TempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() /
                     ("swarmfuse_kill_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

// Starts the CLI with `args`, stdout and stderr to `log`.
pid_t Start(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> all = {SWARMFUSE_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

// Waits for `pid`; its exit status, or -1 when it was killed.
int Wait(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Runs the CLI to the end; its wall time in seconds.
double RunToEnd(const std::vector<std::string>& args, const fs::path& log) {
  const auto t0 = Clock::now();
  EXPECT_EQ(Wait(Start(args, log)), 0) << io::ReadFileText(log).value_or("");
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Starts the CLI and kills it after `seconds`; false if it had finished.
bool RunAndKill(const std::vector<std::string>& args, const fs::path& log, double seconds) {
  const pid_t pid = Start(args, log);
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  const bool killed = ::kill(pid, SIGKILL) == 0;
  return Wait(pid) == -1 && killed;
}

// Starts the CLI and kills it the moment `caught()` holds (polled every
// 0.1 ms), e.g. when a temporary file appears; false if it finished first.
bool RunAndKillWhen(const std::vector<std::string>& args, const fs::path& log,
                    const std::function<bool()>& caught) {
  const pid_t pid = Start(args, log);
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (caught()) {
      ::kill(pid, SIGKILL);
      return Wait(pid) == -1;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  return false;
}

bool HasTemporary(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().filename().string().find(".tmp-") != std::string::npos) return true;
  }
  return false;
}

// Files under real names (not "*.tmp-*") in `dir`.
std::vector<fs::path> RealFiles(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec)) {
    if (e.is_regular_file() && e.path().filename().string().find(".tmp-") == std::string::npos) {
      out.push_back(e.path());
    }
  }
  return out;
}

// Kills `args` + [out] at `n` moments over 0.3–1.1 of its uninterrupted wall
// time, then `n` times the moment it has a temporary file (mid-write), and
// checks what it left with `check(out)`; returns the kills caught mid-write.
int KillRepeatedly(const std::vector<std::string>& args, const fs::path& ref, const fs::path& out,
                   int n, const std::function<void(const fs::path&, int)>& check) {
  const fs::path log = TempDir("log");
  auto with = [&](const fs::path& dir) {
    std::vector<std::string> a = args;
    a.push_back(dir.string());
    return a;
  };
  const double t = RunToEnd(with(ref), log);
  int mid_write = 0;
  for (int i = 0; i < 2 * n; ++i) {
    fs::remove_all(out);
    if (i < n) {
      RunAndKill(with(out), log, t * (0.3 + 0.8 * i / n));
    } else {
      RunAndKillWhen(with(out), log, [&] { return HasTemporary(out); });
    }
    mid_write += HasTemporary(out);
    check(out, i);
  }
  fs::remove_all(log);
  return mid_write;
}

// `simulate` killed: the directory is the full log (it validates, and equals
// the uninterrupted one) or lacks meta.yaml, so that every reader refuses it.
TEST(KillTest, AKilledSimulateNeverLeavesALogThatLooksComplete) {
  const fs::path ref = TempDir("sim_ref"), out = TempDir("sim");
  const std::string scenario = (SourceDir() / "tests/data/short_two_drone.yaml").string();
  int incomplete = 0;
  const int mid = KillRepeatedly(
      {"simulate", "--scenario", scenario, "--quiet", "--force", "--out"}, ref, out, 6,
      [&](const fs::path& dir, int i) {
        if (!fs::exists(dir / "meta.yaml")) {
          ++incomplete;
          EXPECT_THROW(io::ReadLog(dir), io::LogError) << "kill " << i;
          return;
        }
        ASSERT_TRUE(io::ValidateLog(dir).ok()) << "kill " << i;
        for (const char* f : {"vio.csv", "uwb.csv", "detections.csv", "groundtruth.csv"}) {
          EXPECT_EQ(io::ReadFileText(dir / f), io::ReadFileText(ref / f)) << f << ", kill " << i;
        }
      });
  EXPECT_GT(incomplete, 0) << "no kill landed before the log was complete";
  EXPECT_GT(mid, 0) << "no kill landed mid-write";
  RecordProperty("kills_mid_write", mid);
  fs::remove_all(ref);
  fs::remove_all(out);
}

// `run` killed: the results read back whole (as the uninterrupted run's) or
// not at all (run.json, written last, is missing).
TEST(KillTest, AKilledRunNeverLeavesResultsThatLookComplete) {
  const fs::path log_dir = TempDir("run_log"), ref = TempDir("run_ref"), out = TempDir("run");
  const fs::path console = TempDir("run_console");
  RunToEnd({"simulate", "--scenario", (SourceDir() / "tests/data/short_two_drone.yaml").string(),
            "--quiet", "--out", log_dir.string()},
           console);
  size_t want = 0;
  int incomplete = 0;
  const int mid = KillRepeatedly(
      {"run", "--log", log_dir.string(), "--out"}, ref, out, 4, [&](const fs::path& dir, int i) {
        if (want == 0) want = eval::ReadResults(ref).estimates.size();
        if (!fs::exists(dir / "run.json")) {
          ++incomplete;
          if (fs::is_directory(dir)) {
            EXPECT_THROW(eval::ReadResults(dir), io::LogError);
          }
          return;
        }
        EXPECT_EQ(eval::ReadResults(dir).estimates.size(), want) << "kill " << i;
      });
  EXPECT_GT(incomplete, 0);
  EXPECT_GT(mid, 0) << "no kill landed mid-write";
  RecordProperty("kills_mid_write", mid);
  for (const fs::path& p : {log_dir, ref, out, console}) fs::remove_all(p);
}

// An experiment killed in flight: runs.csv and every time series under its
// real name are whole; --resume then finishes it and keeps the finished runs.
TEST(KillTest, AKilledExperimentResumesWithoutRedoingFinishedRuns) {
  const fs::path dir = TempDir("exp"), log = TempDir("exp_log");
  fs::create_directories(dir);
  fs::copy(SourceDir() / "tests/data/short_two_drone.yaml", dir / "short.yaml");
  std::ofstream(dir / "exp.yaml") << "scenarios: [short.yaml]\nseeds: [1, 2, 3, 4, 5, 6]\n"
                                     "windows: [10]\npruning: [false]\nstrategies: [drop]\n";
  const std::vector<std::string> args = {
      "experiment", "--config", (dir / "exp.yaml").string(), "--jobs",
      "1",          "--out",    (dir / "out").string()};
  // Kill once at least one run is in runs.csv.
  const pid_t pid = Start(args, log);
  const auto deadline = Clock::now() + std::chrono::minutes(10);
  size_t before = 0;
  while (Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (!fs::exists(dir / "out/runs.csv")) continue;
    before = ReadRunsCsv(dir / "out/runs.csv", dir / "out/pairs.csv").size();
    if (before > 0) break;
  }
  ::kill(pid, SIGKILL);
  Wait(pid);
  ASSERT_GT(before, 0u);
  const std::vector<RunRow> kept = ReadRunsCsv(dir / "out/runs.csv", dir / "out/pairs.csv");
  ASSERT_LT(kept.size(), 6u) << "the experiment finished before the kill";
  for (const fs::path& f : RealFiles(dir / "out/timeseries")) {
    const std::string text = io::ReadFileText(f).value_or("");
    EXPECT_TRUE(!text.empty() && text.back() == '\n') << f << " is cut";
  }

  std::vector<std::string> resume = args;
  resume.push_back("--resume");
  RunToEnd(resume, log);
  EXPECT_NE(io::ReadFileText(log).value_or("").find(std::to_string(kept.size()) +
                                                    " runs kept from before (--resume)"),
            std::string::npos)
      << io::ReadFileText(log).value_or("");
  const std::vector<RunRow> all = ReadRunsCsv(dir / "out/runs.csv", dir / "out/pairs.csv");
  ASSERT_EQ(all.size(), 6u);
  for (const RunRow& k : kept) {
    bool same = false;
    for (const RunRow& r : all) same = same || (r.run_id == k.run_id && r.wall_s == k.wall_s);
    EXPECT_TRUE(same) << k.run_id << " was run again";
  }
  EXPECT_TRUE(fs::exists(dir / "out/summary.md"));
  fs::remove_all(dir);
  fs::remove_all(log);
}

}  // namespace
}  // namespace swarmfuse::apps
