// Test helpers: the real EuRoC V1_01 cam0 images (95 frames, nearly static start of the flight)
// and their FAST/BRIEF descriptions.
#pragma once

#include "pose_graph/place_recognition/brief_descriptor.h"
#include "pose_graph/place_recognition/fast_corners.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace pose_graph {
namespace testing {

inline std::string eurocImageDir() {
  return std::string(VINS_SHARED_DATA_DIR) + "/euroc_v101_micro/mav0/cam0/data";
}

// Sorted by time stamp (the file names); empty when the data folder is absent.
inline std::vector<std::string> eurocImagePaths() {
  std::vector<std::string> paths;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(eurocImageDir(), error)) {
    if (entry.path().extension() == ".png") paths.push_back(entry.path().string());
  }
  std::sort(paths.begin(), paths.end());
  return paths;
}

inline std::vector<cv::Mat> loadEurocImages(int step = 1) {
  std::vector<cv::Mat> images;
  const std::vector<std::string> paths = eurocImagePaths();
  for (size_t i = 0; i < paths.size(); i += step) {
    images.push_back(cv::imread(paths[i], cv::IMREAD_GRAYSCALE));
  }
  return images;
}

// Grey sample images of scikit-image (Debian's python3-skimage): unrelated to the EuRoC room.
inline std::vector<cv::Mat> loadUnrelatedImages() {
  const std::string dir = "/usr/lib/python3/dist-packages/skimage/data/";
  std::vector<cv::Mat> images;
  for (const char* name : {"astronaut.png", "brick.png", "camera.png", "coffee.png", "chelsea.png",
                           "grass.png", "gravel.png", "rocket.jpg", "page.png", "moon.png",
                           "motorcycle_left.png", "retina.jpg"}) {
    cv::Mat image = cv::imread(dir + name, cv::IMREAD_GRAYSCALE);
    if (!image.empty()) images.push_back(image);
  }
  return images;
}

inline std::vector<BriefDescriptor> describeFast(const BriefExtractor& brief, const cv::Mat& grey,
                                                 int max_corners = 500) {
  return brief.compute(grey, detectStrongestFastCorners(grey, 20, max_corners));
}

}  // namespace testing
}  // namespace pose_graph
