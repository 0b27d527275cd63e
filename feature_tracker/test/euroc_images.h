// Test helper: the real EuRoC V1_01 cam0 images listed in data.csv (time stamp ns, file name).
#pragma once

#include <string>
#include <vector>

#include "asl_images.h"

namespace feature_tracker {
namespace testing {

using EurocImage = AslImage;

inline std::string eurocCam0Dir() {
  return std::string(VINS_SHARED_DATA_DIR) + "/euroc_v101_micro/mav0/cam0";
}

// Empty when the data folder is absent.
inline std::vector<EurocImage> listEurocImages() { return listAslImages(eurocCam0Dir()); }

}  // namespace testing
}  // namespace feature_tracker
