// Test helper: the real EuRoC V1_01 cam0 images listed in data.csv (time stamp ns, file name).
#pragma once

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace feature_tracker {
namespace testing {

struct EurocImage {
  double timestamp;  // s
  std::string path;
};

inline std::string eurocCam0Dir() {
  return std::string(VINS_SHARED_DATA_DIR) + "/euroc_v101_micro/mav0/cam0";
}

// Empty when the data folder is absent.
inline std::vector<EurocImage> listEurocImages() {
  std::vector<EurocImage> images;
  std::ifstream csv(eurocCam0Dir() + "/data.csv");
  std::string line;
  while (std::getline(csv, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string stamp, file;
    if (!std::getline(ss, stamp, ',') || !std::getline(ss, file)) continue;
    while (!file.empty() && (file.back() == '\r' || file.back() == ' ')) file.pop_back();
    while (!file.empty() && file.front() == ' ') file.erase(file.begin());
    images.push_back({std::stod(stamp) * 1e-9, eurocCam0Dir() + "/data/" + file});
  }
  return images;
}

}  // namespace testing
}  // namespace feature_tracker
