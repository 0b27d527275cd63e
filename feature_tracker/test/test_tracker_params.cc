// loadTrackerParams: the real EuRoC config loads; every missing, mistyped or out-of-range key is
// a ConfigError that names the key and the file.
#include "feature_tracker/tracker_params.h"

#include <camera_model/config_file.h>
#include <gtest/gtest.h>
#include <vins_test/config_variants.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <sys/stat.h>

namespace feature_tracker {
namespace {

using vins_test::kEurocConfig;
using vins_test::readFile;

std::string makeTempDir() {
  char name[] = "/tmp/feature_tracker_params_XXXXXX";
  const char* dir = mkdtemp(name);
  EXPECT_NE(dir, nullptr);
  return dir ? dir : "/tmp";
}

std::string writeConfig(const std::string& dir, const std::string& text) {
  static int counter = 0;
  const std::string path = dir + "/config_" + std::to_string(counter++) + ".yaml";
  std::ofstream(path) << text;
  return path;
}

// The EuRoC config with the top-level line "key: ..." replaced (or removed when line is empty).
std::string withLine(const std::string& key, const std::string& line) {
  const std::string text = readFile(kEurocConfig);
  const std::regex pattern("(^|\n)" + key + ":[^\n]*");
  EXPECT_TRUE(std::regex_search(text, pattern)) << key;
  return std::regex_replace(text, pattern, "$1" + line, std::regex_constants::format_first_only);
}

int g_error_cases = 0;
int g_error_cases_naming_key = 0;

void expectErrorNaming(const std::string& config_path, const std::string& key,
                       const std::string& vins_folder = "") {
  ++g_error_cases;
  try {
    loadTrackerParams(config_path, vins_folder);
    ADD_FAILURE() << "expected a ConfigError for key " << key;
  } catch (const camera_model::ConfigError& e) {
    const std::string msg = e.what();
    std::printf("  error: %s\n", msg.c_str());
    const bool names_key = msg.find("'" + key + "'") != std::string::npos;
    const bool names_file = msg.find(config_path) != std::string::npos;
    EXPECT_TRUE(names_key) << msg;
    EXPECT_TRUE(names_file) << msg;
    if (names_key && names_file) ++g_error_cases_naming_key;
  }
}

TEST(TrackerParams, LoadsTheEurocConfig) {
  const TrackerParams p = loadTrackerParams(kEurocConfig);
  EXPECT_EQ(p.image_topic, "/cam0/image_raw");
  EXPECT_EQ(p.max_cnt, 150);
  EXPECT_EQ(p.min_dist, 30);
  EXPECT_DOUBLE_EQ(p.freq, 10.0);
  EXPECT_DOUBLE_EQ(p.f_threshold, 1.0);
  EXPECT_TRUE(p.show_track);
  EXPECT_TRUE(p.equalize);
  EXPECT_FALSE(p.fisheye);
  EXPECT_EQ(p.image_width, 752);
  EXPECT_EQ(p.image_height, 480);
  ASSERT_TRUE(p.camera);
  EXPECT_EQ(p.camera->modelType(), camera_model::ModelType::kPinhole);
  EXPECT_TRUE(p.fisheye_mask.empty());
  std::printf("  figure: EuRoC config max_cnt = %d (threshold 150)\n", p.max_cnt);
}

TEST(TrackerParams, EveryBadKeyIsNamed) {
  const std::string dir = makeTempDir();
  struct Case {
    std::string key;
    std::string line;
  };
  const std::vector<Case> cases = {
      {"image_topic", ""},           {"image_topic", "image_topic: 5"},
      {"image_topic", "image_topic: \"\""},
      {"max_cnt", ""},               {"max_cnt", "max_cnt: \"many\""},
      {"max_cnt", "max_cnt: 0"},     {"max_cnt", "max_cnt: 12.5"},
      {"min_dist", ""},              {"min_dist", "min_dist: -1"},
      {"min_dist", "min_dist: \"far\""},
      {"freq", ""},                  {"freq", "freq: -1"},   {"freq", "freq: \"fast\""},
      {"F_threshold", ""},           {"F_threshold", "F_threshold: 0"},
      {"F_threshold", "F_threshold: -0.5"},
      {"show_track", ""},            {"show_track", "show_track: 2"},
      {"equalize", ""},              {"equalize", "equalize: \"yes\""},
      {"fisheye", ""},               {"fisheye", "fisheye: 3"},
      {"track_every_image", "track_every_image: 2"},
      {"track_every_image", "track_every_image: \"always\""},
      {"image_width", ""},           {"image_width", "image_width: 0"},
      {"image_height", "image_height: \"tall\""},
      {"model_type", "model_type: SPHERICAL"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.key + " <- '" + c.line + "'");
    expectErrorNaming(writeConfig(dir, withLine(c.key, c.line)), c.key);
  }
  std::filesystem::remove_all(dir);
  std::printf("  figure: bad-key cases whose ConfigError names key and file = %d/%d "
              "(threshold %d)\n",
              g_error_cases_naming_key, g_error_cases, g_error_cases);
  EXPECT_EQ(g_error_cases_naming_key, g_error_cases);
}

TEST(TrackerParams, TrackEveryImageIsOptional) {
  EXPECT_FALSE(loadTrackerParams(kEurocConfig).track_every_image);
  const std::string dir = makeTempDir();
  EXPECT_FALSE(
      loadTrackerParams(writeConfig(dir, withLine("track_every_image", ""))).track_every_image);
  EXPECT_TRUE(loadTrackerParams(writeConfig(dir, withLine("track_every_image",
                                                          "track_every_image: 1")))
                  .track_every_image);
  std::filesystem::remove_all(dir);
}

TEST(TrackerParams, MissingFileIsAConfigError) {
  EXPECT_THROW(loadTrackerParams("/nonexistent/feature_tracker.yaml"), camera_model::ConfigError);
}

TEST(TrackerParams, FisheyeMaskIsLoadedOrAClearError) {
  const std::string dir = makeTempDir();
  const std::string config = writeConfig(dir, withLine("fisheye", "fisheye: 1"));
  // No vins_folder, then a folder without the mask: generated from the camera model.
  for (const std::string& folder : {std::string(), dir}) {
    const TrackerParams generated = loadTrackerParams(config, folder);
    std::printf("  %s\n", generated.fisheye_mask_origin.c_str());
    EXPECT_TRUE(generated.fisheye_mask_path.empty());
    ASSERT_EQ(generated.fisheye_mask.size(), cv::Size(752, 480));
    EXPECT_NE(generated.fisheye_mask_origin.find("generated"), std::string::npos);
    EXPECT_EQ(generated.fisheye_mask.at<uchar>(240, 376), 255);
    EXPECT_EQ(generated.fisheye_mask.at<uchar>(0, 0), 0);  // the border
  }

  // fisheye_mask_angle: a narrower cone opens fewer pixels; out of range is named.
  const TrackerParams narrow = loadTrackerParams(
      writeConfig(dir, withLine("fisheye", "fisheye: 1\nfisheye_mask_angle: 20")), "");
  const TrackerParams wide = loadTrackerParams(config, "");
  EXPECT_LT(cv::countNonZero(narrow.fisheye_mask), 0.5 * cv::countNonZero(wide.fisheye_mask));
  EXPECT_NE(narrow.fisheye_mask_origin.find("within 20 deg"), std::string::npos);
  expectErrorNaming(writeConfig(dir, withLine("fisheye", "fisheye: 1\nfisheye_mask_angle: 5")),
                    "fisheye_mask_angle", "");

  ASSERT_EQ(mkdir((dir + "/config").c_str(), 0755), 0);
  const std::string mask_path = dir + "/config/fisheye_mask.jpg";
  // A wrong-size mask is refused, naming the file and both sizes.
  ASSERT_TRUE(cv::imwrite(mask_path, cv::Mat(100, 100, CV_8UC1, cv::Scalar(255))));
  expectErrorNaming(config, "fisheye", dir);
  try {
    loadTrackerParams(config, dir);
  } catch (const camera_model::ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(mask_path), std::string::npos) << msg;
    EXPECT_NE(msg.find("100x100"), std::string::npos) << msg;
    EXPECT_NE(msg.find("752x480"), std::string::npos) << msg;
  }
  // A file that is not an image is refused too (not silently replaced by a generated mask).
  std::ofstream(mask_path) << "not a JPEG";
  expectErrorNaming(config, "fisheye", dir);

  // A disc mask of the right size: loaded and binarized (JPEG noise removed).
  cv::Mat disc(480, 752, CV_8UC1, cv::Scalar(0));
  cv::circle(disc, cv::Point(376, 240), 200, cv::Scalar(255), cv::FILLED);
  ASSERT_TRUE(cv::imwrite(mask_path, disc));
  const TrackerParams p = loadTrackerParams(config, dir);
  EXPECT_TRUE(p.fisheye);
  EXPECT_EQ(p.fisheye_mask_path, mask_path);
  ASSERT_EQ(p.fisheye_mask.size(), cv::Size(752, 480));
  EXPECT_EQ(p.fisheye_mask.at<uchar>(240, 376), 255);
  EXPECT_EQ(p.fisheye_mask.at<uchar>(5, 5), 0);
  cv::Mat not_binary = (p.fisheye_mask != 0) & (p.fisheye_mask != 255);
  EXPECT_EQ(cv::countNonZero(not_binary), 0);
  const double open_fraction = cv::countNonZero(p.fisheye_mask) / (752.0 * 480.0);
  std::filesystem::remove_all(dir);
  std::printf("  figure: fisheye mask open fraction = %.3f (threshold 0.348 +- 0.01)\n",
              open_fraction);
  EXPECT_NEAR(open_fraction, CV_PI * 200 * 200 / (752.0 * 480.0), 0.01);
}

}  // namespace
}  // namespace feature_tracker
