// The image stream's health, for the tracker node's /diagnostics status "image stream": what
// happened to the images in the last kRecentWindow seconds (rejected by kind, converted from a
// colour encoding, tracks restarted after a gap: WARN), silence (ERROR) and the features
// tracked. ROS-free; not thread-safe.
#pragma once

#include <deque>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "feature_tracker/frame_result.h"

namespace feature_tracker {

class ImageStreamHealth {
 public:
  static constexpr double kRecentWindow = 5.0;  // s
  static constexpr double kTimeout = 1.0;       // s without an image: the stream is lost

  enum class Level { kOk, kWarn, kError };
  struct Report {
    Level level = Level::kOk;
    std::string message;
    std::vector<std::pair<std::string, std::string>> values;
  };

  // An image that arrived at `arrival` (s) and what the tracker made of it.
  void onImage(double arrival, const FrameResult& result);
  // Something that happened to an image before tracking (refused or converted), e.g. "images
  // converted from rgb8 to grey".
  void onInputEvent(double arrival, const std::string& what);

  Report report(double now) const;

 private:
  void note(double arrival, const std::string& what);

  std::deque<std::pair<double, std::string>> recent_;
  std::map<std::string, size_t> totals_;
  std::optional<double> last_image_;
  size_t published_features_ = 0;
};

}  // namespace feature_tracker
