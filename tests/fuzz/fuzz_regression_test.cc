// Every seed of tests/fuzz/corpus/<target>/ and every input a fuzzer once
// crashed on (tests/fuzz/regressions/<target>/) must satisfy the reader
// contract, in the plain and in the sanitizer build.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "io/csv_reader.h"
#include "tests/fuzz/fuzz_checks.h"
#include "tests/fuzz/log_template.h"

namespace swarmfuse::fuzz {
namespace {

namespace fs = std::filesystem;

fs::path SourceDir() {
  const char* env = std::getenv("SWARMFUSE_SOURCE_DIR");
  return env ? fs::path(env) : fs::current_path();
}

// Runs the target's check on every file of `kind`/<target>/.
void CheckAll(const std::string& kind, bool need_files) {
  for (const FuzzTarget& t : FuzzTargets()) {
    const fs::path dir = SourceDir() / "tests" / "fuzz" / kind / t.name;
    if (!fs::is_directory(dir)) {
      EXPECT_FALSE(need_files) << "no " << kind << " for " << t.name << " at " << dir;
      continue;
    }
    int n = 0;
    for (const auto& entry : fs::directory_iterator(dir)) {
      const auto text = io::ReadFileText(entry.path());
      ASSERT_TRUE(text) << entry.path();
      const Violation v = t.check(*text);
      EXPECT_FALSE(v) << t.name << ": " << entry.path().filename().string() << ": " << *v;
      ++n;
    }
    EXPECT_TRUE(n > 0 || !need_files) << dir << " is empty";
  }
}

TEST(FuzzRegressionTest, EverySeedSatisfiesTheContract) { CheckAll("corpus", true); }

TEST(FuzzRegressionTest, EveryInputAFuzzerCrashedOnSatisfiesTheContract) {
  CheckAll("regressions", false);
}

// The log targets' first seed is the template file itself, as the log writer
// formats it today. SWARMFUSE_UPDATE_FUZZ_SEEDS=1 rewrites the seeds.
TEST(FuzzRegressionTest, LogSeedsAreTheTemplateFiles) {
  const fs::path tmp = ScratchDir() / "seed_check";
  WriteTemplateLog(tmp);
  const bool update = std::getenv("SWARMFUSE_UPDATE_FUZZ_SEEDS") != nullptr;
  for (const char* file :
       {"vio.csv", "uwb.csv", "detections.csv", "groundtruth.csv", "meta.yaml"}) {
    const std::string name =
        std::string("log_") + std::string(file).substr(0, std::string(file).find('.'));
    const fs::path seed = SourceDir() / "tests" / "fuzz" / "corpus" / name / "template";
    const auto want = io::ReadFileText(tmp / file);
    ASSERT_TRUE(want);
    if (update) WriteText(seed, *want);
    EXPECT_EQ(io::ReadFileText(seed).value_or(""), *want)
        << seed << " is not the template; rerun with SWARMFUSE_UPDATE_FUZZ_SEEDS=1";
  }
}

// The importer seeds are datasets the importers read (a fuzzer learns
// little from inputs that all fail at the first line).
TEST(FuzzRegressionTest, ImporterSeedsImport) {
  const std::pair<const char*, importers::ImportResult (*)(std::string_view)> importers[] = {
      {"import_miluv", ImportPackedMiluv},
      {"import_murp", ImportPackedMurp},
      {"import_mrclam", ImportPackedMrclam}};
  for (const auto& [name, import] : importers) {
    for (const auto& e : fs::directory_iterator(SourceDir() / "tests" / "fuzz" / "corpus" / name)) {
      const auto text = io::ReadFileText(e.path());
      ASSERT_TRUE(text);
      try {
        const importers::ImportResult r = import(*text);
        EXPECT_GT(r.log.vio.size(), 10u) << e.path();
        EXPECT_FALSE(r.log.uwb.empty() && r.log.detections.empty()) << e.path();
      } catch (const std::exception& ex) {
        ADD_FAILURE() << e.path() << ": " << ex.what();
      }
    }
  }
}

TEST(FuzzRegressionTest, SplitPiecesCutsAtSeparatorLines) {
  const auto p = SplitPieces("a\nb\n@@@@\nc\n@@@@\n");
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0], "a\nb\n");
  EXPECT_EQ(p[1], "c\n");
  EXPECT_EQ(p[2], "");
}

}  // namespace
}  // namespace swarmfuse::fuzz
