// Decides which frames are published so the output rate stays at `freq` Hz (the original's
// scheme: count published frames since a reference time; restart the count once the achieved
// rate matches, so the estimate tracks the recent rate rather than the whole history).
#pragma once

namespace feature_tracker {

class PublishRateLimiter {
 public:
  // freq_hz = 0 publishes every frame.
  explicit PublishRateLimiter(double freq_hz);

  // Starts counting at `timestamp` with that frame counted as published (the first frame of a
  // track is always processed in full).
  void reset(double timestamp);
  bool hasReference() const { return has_reference_; }

  // True if the frame at `timestamp` (> the reference time) is to be published; counts it then.
  bool shouldPublish(double timestamp);

 private:
  double freq_hz_;
  bool has_reference_ = false;
  double reference_time_ = 0.0;
  int published_since_reference_ = 0;
};

}  // namespace feature_tracker
