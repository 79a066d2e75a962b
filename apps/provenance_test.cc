#include "apps/provenance.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "apps/build_info.h"

namespace swarmfuse::apps {
namespace {

namespace fs = std::filesystem;

class ProvenanceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("provenance_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void Write(const fs::path& p, const std::string& text) {
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
  }
  fs::path dir_;
};

TEST_F(ProvenanceTest, Sha256MatchesTheStandardVectors) {
  // FIPS 180-2 examples.
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST_F(ProvenanceTest, FileHashEqualsTheHashOfItsBytesAcrossReadChunks) {
  std::string big(3 * (1 << 20) + 17, '\0');
  for (size_t i = 0; i < big.size(); ++i) big[i] = static_cast<char>((i * 131) % 251);
  Write(dir_ / "big.bin", big);
  EXPECT_EQ(FileSha256Hex(dir_ / "big.bin"), Sha256Hex(big));
  EXPECT_THROW(
      {
        try {
          FileSha256Hex(dir_ / "missing.csv");
        } catch (const std::runtime_error& e) {
          EXPECT_NE(std::string(e.what()).find("missing.csv"), std::string::npos) << e.what();
          throw;
        }
      },
      std::runtime_error);
}

TEST_F(ProvenanceTest, RecordsTheBuildTheConfigAndEveryLogFile) {
  Write(dir_ / "log" / "meta.yaml", "drones: [0, 1]\n");
  Write(dir_ / "log" / "vio.csv", "t,drone\n");
  Write(dir_ / "log" / "images" / "0.txt", "x");
  Write(dir_ / "my.yaml", "estimator:\n  window: 20\n");
  LogMeta meta;
  meta.provenance.kind = "simulated";
  meta.provenance.scenario = "three_drone";
  meta.provenance.seed = 7;
  const nlohmann::json j = ProvenanceJson({"run", dir_ / "log", &meta, "swarmfuse", "proposed",
                                           dir_ / "my.yaml", "estimator:\n  use_uwb: true\n"});
  EXPECT_EQ(j["swarmfuse_version"], GetBuildInfo().version);
  EXPECT_EQ(j["git_commit"], GetBuildInfo().git_commit);
  EXPECT_FALSE(j["git_commit"].get<std::string>().empty());
  EXPECT_EQ(j["command"], "run");
  EXPECT_FALSE(j["command_line"].empty());  // this test binary's argv
  EXPECT_EQ(j["method"], "swarmfuse");
  EXPECT_EQ(j["preset"], "proposed");
  EXPECT_EQ(j["config"]["sha256"], Sha256Hex("estimator:\n  window: 20\n"));
  EXPECT_EQ(j["config"]["text"], "estimator:\n  window: 20\n");
  EXPECT_EQ(j["effective_options"], "estimator:\n  use_uwb: true\n");
  EXPECT_EQ(j["log"]["provenance"]["kind"], "simulated");
  EXPECT_EQ(j["log"]["provenance"]["scenario"], "three_drone");
  EXPECT_EQ(j["log"]["provenance"]["seed"], 7);
  const auto& files = j["log"]["files_sha256"];
  ASSERT_EQ(files.size(), 3u) << files.dump();
  EXPECT_EQ(files["vio.csv"], Sha256Hex("t,drone\n"));
  EXPECT_EQ(files["images/0.txt"], Sha256Hex("x"));
}

TEST_F(ProvenanceTest, WritesTheFileAndReadsBackTheSameJson) {
  WriteProvenance(dir_ / "results", {"experiment", "", nullptr, "", "", ""});
  std::ifstream in(dir_ / "results" / kProvenanceFile);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["command"], "experiment");
  EXPECT_FALSE(j.contains("log"));
  EXPECT_FALSE(j.contains("config"));
}

TEST_F(ProvenanceTest, OutputDirMustBeAbsentOrEmptyUnlessForced) {
  EXPECT_TRUE(OutputDirUsable(dir_ / "absent", false));
  fs::create_directories(dir_ / "empty");
  EXPECT_TRUE(OutputDirUsable(dir_ / "empty", false));
  Write(dir_ / "full" / "estimates_0.csv", "t\n");
  EXPECT_FALSE(OutputDirUsable(dir_ / "full", false));
  EXPECT_TRUE(OutputDirUsable(dir_ / "full", true));
  EXPECT_FALSE(OutputDirUsable(dir_ / "full" / "estimates_0.csv", false));  // a file
}

}  // namespace
}  // namespace swarmfuse::apps
