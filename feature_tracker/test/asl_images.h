// Test and benchmark helper: the images of an ASL (EuRoC) camera folder, as listed in its
// data.csv (time stamp ns, file name), in file order.
#pragma once

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace feature_tracker {
namespace testing {

struct AslImage {
  double timestamp;  // s
  std::string path;
};

// Empty when `cam0_dir`/data.csv is absent.
inline std::vector<AslImage> listAslImages(const std::string& cam0_dir) {
  std::vector<AslImage> images;
  std::ifstream csv(cam0_dir + "/data.csv");
  std::string line;
  while (std::getline(csv, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string stamp, file;
    if (!std::getline(ss, stamp, ',') || !std::getline(ss, file)) continue;
    while (!file.empty() && (file.back() == '\r' || file.back() == ' ')) file.pop_back();
    while (!file.empty() && file.front() == ' ') file.erase(file.begin());
    images.push_back({std::stod(stamp) * 1e-9, cam0_dir + "/data/" + file});
  }
  return images;
}

}  // namespace testing
}  // namespace feature_tracker
