// The visual front end (paper IV-A): KLT tracking of the previous image's features, fundamental-
// matrix RANSAC against the previous published frame, a minimum-distance mask that favours long
// tracks, Shi-Tomasi corners to refill, undistortion to the normalized plane and per-feature
// velocities. ROS-free; one instance per camera.
#pragma once

#include <opencv2/core.hpp>
#include <limits>
#include <vector>

#include "feature_tracker/clahe_equalizer.h"
#include "feature_tracker/frame_result.h"
#include "feature_tracker/fundamental_outlier_rejector.h"
#include "feature_tracker/masked_corner_detector.h"
#include "feature_tracker/publish_rate_limiter.h"
#include "feature_tracker/tracker_params.h"

namespace feature_tracker {

class FeatureTracker {
 public:
  // Optical flow: 16x16 window on 4 pyramid levels (maxLevel 3). The original's 21x21 costs twice
  // as much here: OpenCV's Lucas-Kanade vectorizes 8 window columns at a time, and 21 leaves 5
  // scalar columns that cost as much as the 16 vector ones. On the rendered EuRoC bags 16 was
  // also no less accurate.
  static constexpr int kFlowWindow = 16;
  static constexpr int kFlowMaxLevel = 3;
  // A gap (s) between consecutive images above this: the tracks restart (forward: the stream goes
  // on; backwards: a new stream, result.restarted).
  static constexpr double kMaxTimeGap = 1.0;
  // Features closer than this (px) to the image edge are dropped.
  static constexpr int kBorder = 1;
  // Images that will not be published are skipped (unless track_every_image) while the 90th
  // percentile of the features' motion over the last published interval is at most this (px):
  // skipping makes the flow's step that interval, and this keeps the step within half the
  // pyramid's capture range (half window 7.5 px at level 3 = 60 px at full resolution).
  static constexpr double kMaxSkippingMotion =
      0.5 * (0.5 * (kFlowWindow - 1) * (1 << kFlowMaxLevel));
  // Fewer features tracked over an interval than this: the motion counts as unknown (no skipping).
  static constexpr size_t kMinMotionSamples = 8;

  // Throws std::invalid_argument on inconsistent parameters (no camera, bad sizes or counts).
  explicit FeatureTracker(const TrackerParams& params);

  // Processes one CV_8UC1 image of image_width x image_height taken at `timestamp` (s).
  // Time stamps: equal to the previous one -> rejected; older by <= kMaxTimeGap -> rejected
  // (out of order); newer by > kMaxTimeGap -> the tracks restart with this image
  // (result.tracks_reset), older by more -> a new stream (result.restarted). A rejected image leaves the tracker state untouched. An image that the
  // rate limit does not publish is tracked (kTrackedOnly) or, while the motion is slow, skipped
  // (kSkipped, see kMaxSkippingMotion). Never throws on bad input: the status says what happened.
  FrameResult processImage(const cv::Mat& image, double timestamp);

  // Forgets all tracks; the next image starts a new track (ids keep increasing).
  void restart();

  const TrackerParams& params() const { return params_; }
  // Features currently tracked (after the last processed image).
  size_t trackedCount() const { return current_pixels_.size(); }

 private:
  // False (with the rejection status and message set) if the image or its time stamp is unusable.
  bool acceptInput(const cv::Mat& image, double timestamp, FrameResult& result) const;
  bool maySkipImage() const;
  // Sets published_motion_px_ from the features tracked since the previous published frame.
  void measurePublishedMotion();
  void equalize(const cv::Mat& image);
  void trackFromPreviousImage(FrameStats& stats);
  // Undistorts features [first, end) to the normalized plane; drops and counts the failures.
  int liftCurrentFeatures(size_t first);
  void rejectEpipolarOutliers(FrameStats& stats);
  void pruneByMinimumDistance(FrameStats& stats);
  void detectNewFeatures(FrameStats& stats);
  void fillPublishedFeatures(double timestamp, std::vector<Feature>& features) const;
  void rememberPublishedState(double timestamp);
  // Keeps the features i with keep[i] != 0 in all per-feature arrays (order preserved).
  void keepFeatures(const std::vector<uchar>& keep);
  bool insideImage(const cv::Point2f& p) const;

  TrackerParams params_;
  ClaheEqualizer clahe_;
  PublishRateLimiter rate_limiter_;
  MaskedCornerDetector detector_;
  FundamentalOutlierRejector outlier_rejector_;

  // Image buffers, reused from frame to frame.
  cv::Mat smoothed_;   // the image after the noise-suppressing 3x3 blur
  cv::Mat equalized_;
  cv::Mat working_image_;  // the (possibly equalized) image being processed
  std::vector<cv::Mat> previous_pyramid_, current_pyramid_;
  cv::Mat mask_;

  // Per-feature arrays, index-aligned.
  std::vector<cv::Point2f> previous_pixels_;   // in the previous image (optical-flow input)
  std::vector<cv::Point2f> current_pixels_;    // in the current image
  std::vector<int> ids_;
  std::vector<int> track_lengths_;
  std::vector<cv::Point2f> published_pixels_;  // at the previous published frame
  std::vector<Eigen::Vector2d> published_normalized_;
  std::vector<Eigen::Vector2d> current_normalized_;

  // Scratch.
  std::vector<uchar> flow_status_, keep_;
  std::vector<size_t> order_;
  std::vector<cv::Point2f> new_corners_;
  std::vector<double> motion_px_;

  bool has_previous_image_ = false;
  double previous_timestamp_ = 0.0;
  double published_timestamp_ = 0.0;
  // 90th-percentile feature motion (px) between the last two published frames; infinite when
  // unknown (start of a track, too few features).
  double published_motion_px_ = std::numeric_limits<double>::infinity();
  int next_id_ = 0;
};

}  // namespace feature_tracker
