#include "feature_tracker/image_stream_health.h"

#include <algorithm>

namespace feature_tracker {

void ImageStreamHealth::note(double arrival, const std::string& what) {
  ++totals_[what];
  recent_.emplace_back(arrival, what);
  while (!recent_.empty() && recent_.front().first < arrival - kRecentWindow) recent_.pop_front();
}

void ImageStreamHealth::onImage(double arrival, const FrameResult& result) {
  last_image_ = arrival;
  if (isRejected(result.status)) note(arrival, std::string("images ") + frameStatusName(result.status));
  if (result.tracks_reset) note(arrival, "tracks restarted after an image gap");
  if (result.restarted) note(arrival, "stream restarts (stamps went back)");
  if (isPublished(result.status)) published_features_ = result.features.size();
}

void ImageStreamHealth::onInputEvent(double arrival, const std::string& what) {
  last_image_ = arrival;
  note(arrival, what);
}

ImageStreamHealth::Report ImageStreamHealth::report(double now) const {
  Report r;
  std::map<std::string, size_t> recent;
  for (const auto& [time, what] : recent_) {
    if (time >= now - kRecentWindow) ++recent[what];
  }
  for (const auto& [what, count] : recent) {
    r.message += (r.message.empty() ? "" : "; ") + std::to_string(count) + " " + what;
  }
  if (!recent.empty()) r.level = Level::kWarn;
  if (!last_image_ || now - *last_image_ > kTimeout) {
    r.level = Level::kError;
    r.message = (last_image_ ? "no image for " + std::to_string(now - *last_image_).substr(0, 4) +
                                   " s"
                             : std::string("no image yet")) +
                (r.message.empty() ? "" : "; " + r.message);
  }
  if (r.message.empty()) r.message = "ok";
  r.values.emplace_back("features in the last published frame",
                        std::to_string(published_features_));
  for (const auto& [what, total] : totals_) r.values.emplace_back(what + " (total)",
                                                                   std::to_string(total));
  return r;
}

}  // namespace feature_tracker
