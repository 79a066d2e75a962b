#include "apps/frontend_files.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "io/log_error.h"
#include "io/yaml_field.h"

namespace swarmfuse::apps {
namespace {

namespace fs = std::filesystem;

class FrontendFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("frontend_files_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    cam_.camera.width = 32;
    cam_.camera.height = 16;
  }
  void Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
  }
  std::string LoadError(const ImageRow& row) {
    cv::Mat c, d;
    try {
      LoadImagePair(dir_, row, cam_.camera, &c, &d);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
  FrontendCameraFile cam_;
};

TEST_F(FrontendFilesTest, CameraYamlRoundTrip) {
  cam_.camera.fx = 168.6;
  cam_.baseline_m = 0.06;
  Write("camera.yaml", CameraYamlText(cam_));
  const FrontendCameraFile back = ReadCameraYaml(dir_ / "camera.yaml");
  EXPECT_EQ(back.camera.fx, 168.6);
  EXPECT_EQ(back.camera.width, 32);
  EXPECT_EQ(back.baseline_m, 0.06);
}

TEST_F(FrontendFilesTest, UnknownCameraFieldNamesFileLineAndField) {
  std::string text = CameraYamlText(cam_);
  text += "  exposure_ms: 3\n";
  Write("camera.yaml", text);
  try {
    ReadCameraYaml(dir_ / "camera.yaml");
    FAIL() << "no error";
  } catch (const io::YamlError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("camera.yaml"), std::string::npos) << m;
    EXPECT_NE(m.find("exposure_ms"), std::string::npos) << m;
    EXPECT_GT(e.problem().line, 0);
  }
}

TEST_F(FrontendFilesTest, MissingCameraFieldIsAnError) {
  std::string text = CameraYamlText(cam_);
  text.erase(text.find("  fx:"), text.find("  fy:") - text.find("  fx:"));
  Write("camera.yaml", text);
  EXPECT_THROW(ReadCameraYaml(dir_ / "camera.yaml"), io::YamlError);
}

TEST_F(FrontendFilesTest, MissingOrCorruptImagesNameTheFile) {
  ImageRow row;
  row.color = "c.png";
  row.depth = "d.png";
  row.line = 2;
  EXPECT_NE(LoadError(row).find((dir_ / "c.png").string() + ": image file not found"),
            std::string::npos);
  Write("c.png", "not a png");
  cv::imwrite((dir_ / "d.png").string(), cv::Mat(16, 32, CV_16UC1, cv::Scalar(1000)));
  EXPECT_NE(LoadError(row).find((dir_ / "c.png").string() + ": not a readable image"),
            std::string::npos);
  cv::imwrite((dir_ / "c.png").string(), cv::Mat(16, 32, CV_8UC3, cv::Scalar::all(9)));
  EXPECT_EQ(LoadError(row), "");
}

TEST_F(FrontendFilesTest, DepthOfTheWrongTypeOrSizeNamesTheFile) {
  ImageRow row;
  row.color = "c.png";
  row.depth = "d.png";
  cv::imwrite((dir_ / "c.png").string(), cv::Mat(16, 32, CV_8UC3, cv::Scalar::all(9)));
  cv::imwrite((dir_ / "d.png").string(), cv::Mat(16, 32, CV_8UC1, cv::Scalar(9)));
  EXPECT_NE(LoadError(row).find((dir_ / "d.png").string() + ": depth must be a 16-bit"),
            std::string::npos);
  cv::imwrite((dir_ / "d.png").string(), cv::Mat(8, 32, CV_16UC1, cv::Scalar(9)));
  EXPECT_NE(LoadError(row).find((dir_ / "d.png").string() + ": image is 32x8"), std::string::npos);
}

TEST_F(FrontendFilesTest, ImagesCsvErrorsNameTheLine) {
  Write("images.csv", "t,color,depth\n0.0,c.png,d.png\nx,c.png,d.png\n");
  try {
    ReadImagesCsv(dir_ / "images.csv");
    FAIL() << "no error";
  } catch (const io::LogError& e) {
    EXPECT_EQ(e.issue().line, 3);
    EXPECT_EQ(e.issue().column, "t");
  }
}

}  // namespace
}  // namespace swarmfuse::apps
