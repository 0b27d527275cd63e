#include "feature_tracker/publish_rate_limiter.h"

#include <cmath>
#include <stdexcept>

namespace feature_tracker {

PublishRateLimiter::PublishRateLimiter(double freq_hz) : freq_hz_(freq_hz) {
  if (!(freq_hz >= 0.0) || !std::isfinite(freq_hz)) {
    throw std::invalid_argument("PublishRateLimiter: freq must be finite and >= 0");
  }
}

void PublishRateLimiter::reset(double timestamp) {
  has_reference_ = true;
  reference_time_ = timestamp;
  published_since_reference_ = 1;
}

bool PublishRateLimiter::shouldPublish(double timestamp) {
  if (freq_hz_ == 0.0) return true;
  if (!has_reference_) {
    reset(timestamp);
    return true;
  }
  const double elapsed = timestamp - reference_time_;
  if (!(elapsed > 0.0)) return false;
  const double rate = published_since_reference_ / elapsed;
  if (std::round(rate) > freq_hz_) return false;
  // Achieved rate matches: restart the window here (this frame then is the first of it).
  if (std::abs(rate - freq_hz_) < 0.01 * freq_hz_) {
    reference_time_ = timestamp;
    published_since_reference_ = 0;
  }
  ++published_since_reference_;
  return true;
}

}  // namespace feature_tracker
