#include "feature_tracker/feature_tracker.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace feature_tracker {
namespace {

constexpr double kClaheClipLimit = 3.0;
constexpr int kClaheTiles = 8;
constexpr double kCornerQuality = 0.01;
// Rays this close to the image plane's horizon cannot be put on the z = 1 plane.
constexpr double kMinRayDepth = 1e-6;

using Clock = std::chrono::steady_clock;

// Adds the time since `start` to `total_ms` and restarts `start`.
void lap(Clock::time_point& start, double& total_ms) {
  const Clock::time_point now = Clock::now();
  total_ms += std::chrono::duration<double, std::milli>(now - start).count();
  start = now;
}

template <typename T>
void keepSelected(std::vector<T>& values, const std::vector<uchar>& keep) {
  size_t out = 0;
  for (size_t i = 0; i < values.size(); ++i) {
    if (keep[i]) values[out++] = values[i];
  }
  values.resize(out);
}

MaskedCornerDetector::Options detectorOptions(const TrackerParams& params) {
  MaskedCornerDetector::Options options;
  options.quality_level = kCornerQuality;
  options.min_distance = params.min_dist;
  return options;
}

const TrackerParams& validated(const TrackerParams& params) {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("FeatureTracker: " + what);
  };
  if (!params.camera) fail("no camera model");
  if (params.image_width <= 0 || params.image_height <= 0) fail("image size must be positive");
  if (params.camera->imageWidth() != params.image_width ||
      params.camera->imageHeight() != params.image_height) {
    fail("the camera model's image size differs from image_width x image_height");
  }
  if (params.max_cnt <= 0) fail("max_cnt must be > 0");
  if (params.min_dist < 0) fail("min_dist must be >= 0");
  if (!(params.f_threshold > 0.0)) fail("F_threshold must be > 0");
  if (params.fisheye && params.fisheye_mask.empty()) fail("fisheye is set but there is no mask");
  if (!params.fisheye_mask.empty() &&
      (params.fisheye_mask.type() != CV_8UC1 ||
       params.fisheye_mask.size() != cv::Size(params.image_width, params.image_height))) {
    fail("the fisheye mask must be CV_8UC1 of the image size");
  }
  return params;
}

}  // namespace

FeatureTracker::FeatureTracker(const TrackerParams& params)
    : params_(validated(params)),
      clahe_(kClaheClipLimit, kClaheTiles),
      rate_limiter_(params.freq),
      detector_(detectorOptions(params)),
      outlier_rejector_(params.f_threshold, cv::Size(params.image_width, params.image_height)) {}

void FeatureTracker::restart() {
  previous_pixels_.clear();
  current_pixels_.clear();
  ids_.clear();
  track_lengths_.clear();
  published_pixels_.clear();
  published_normalized_.clear();
  current_normalized_.clear();
  has_previous_image_ = false;
  published_motion_px_ = std::numeric_limits<double>::infinity();
  rate_limiter_ = PublishRateLimiter(params_.freq);
}

bool FeatureTracker::acceptInput(const cv::Mat& image, double timestamp,
                                 FrameResult& result) const {
  std::ostringstream why;
  why.precision(17);
  if (image.empty()) {
    result.status = FrameStatus::kRejectedEmpty;
    why << "empty image";
  } else if (image.type() != CV_8UC1) {
    result.status = FrameStatus::kRejectedWrongType;
    why << "image has " << image.channels() << " channel(s) of depth code " << image.depth()
        << ", expected 8-bit grey";
  } else if (image.cols != params_.image_width || image.rows != params_.image_height) {
    result.status = FrameStatus::kRejectedWrongSize;
    why << "image is " << image.cols << "x" << image.rows << ", expected " << params_.image_width
        << "x" << params_.image_height;
  } else if (!std::isfinite(timestamp)) {
    result.status = FrameStatus::kRejectedBadTimestamp;
    why << "time stamp is not a finite number";
  } else if (has_previous_image_ && timestamp == previous_timestamp_) {
    result.status = FrameStatus::kRejectedRepeatedTimestamp;
    why << "time stamp " << timestamp << " s repeats the previous image's";
  } else if (has_previous_image_ && timestamp < previous_timestamp_ &&
             previous_timestamp_ - timestamp <= kMaxTimeGap) {
    result.status = FrameStatus::kRejectedOutOfOrder;
    why << "time stamp " << timestamp << " s is older than the previous image's ("
        << previous_timestamp_ << " s)";
  } else {
    return true;
  }
  result.message = why.str();
  return false;
}

FrameResult FeatureTracker::processImage(const cv::Mat& image, double timestamp) {
  FrameResult result;
  result.timestamp = timestamp;
  if (!acceptInput(image, timestamp, result)) return result;
  if (has_previous_image_ && std::abs(timestamp - previous_timestamp_) > kMaxTimeGap) {
    // Optical flow across a long gap finds wrong matches as often as right ones: start new
    // tracks. Only a stream that went back in time is a new stream for the estimator.
    const bool backwards = timestamp < previous_timestamp_;
    std::ostringstream why;
    why.precision(17);
    if (backwards) {
      why << "image time stamp jumped back from " << previous_timestamp_ << " s to " << timestamp
          << " s: tracking restarted";
    } else {
      why.precision(3);
      why << "no image for " << timestamp - previous_timestamp_
          << " s: tracks restarted, the stream goes on";
    }
    result.message = why.str();
    result.restarted = backwards;
    result.tracks_reset = !backwards;
    restart();
  }

  // Decided first: a skipped image costs nothing but this check.
  const bool first_image = !has_previous_image_;
  const bool publish = !first_image && rate_limiter_.shouldPublish(timestamp);
  if (!first_image && !publish && maySkipImage()) {
    previous_timestamp_ = timestamp;
    result.status = FrameStatus::kSkipped;
    return result;
  }

  FrameStats& stats = result.stats;
  StageTimes& times = result.times;
  Clock::time_point clock = Clock::now();
  equalize(image);
  lap(clock, times.equalize);
  // Built once per image, with gradients: next image this is the flow's "previous" pyramid.
  cv::buildOpticalFlowPyramid(working_image_, current_pyramid_, cv::Size(kFlowWindow, kFlowWindow),
                              kFlowMaxLevel, true, cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT,
                              false);
  lap(clock, times.pyramid);
  if (first_image) {
    // First image of a track: detection only, published at once (velocities 0): withholding it
    // until the next published frame made the estimator's start, at rest or in motion, one
    // publishing period (0.1 s at 10 Hz) later.
    pruneByMinimumDistance(stats);
    lap(clock, times.mask);
    detectNewFeatures(stats);
    lap(clock, times.detect);
    stats.failed_undistortion += liftCurrentFeatures(0);
    lap(clock, times.undistort);
    fillPublishedFeatures(timestamp, result.features);
    rememberPublishedState(timestamp);
    rate_limiter_.reset(timestamp);
    result.status = FrameStatus::kFirstFrame;
  } else {
    trackFromPreviousImage(stats);
    lap(clock, times.flow);
    if (publish) {
      stats.failed_undistortion += liftCurrentFeatures(0);
      lap(clock, times.undistort);
      rejectEpipolarOutliers(stats);
      lap(clock, times.ransac);
      measurePublishedMotion();
      pruneByMinimumDistance(stats);
      lap(clock, times.mask);
      const size_t first_new = ids_.size();
      detectNewFeatures(stats);
      lap(clock, times.detect);
      stats.failed_undistortion += liftCurrentFeatures(first_new);
      lap(clock, times.undistort);
      fillPublishedFeatures(timestamp, result.features);
      rememberPublishedState(timestamp);
      result.status = FrameStatus::kPublished;
    } else {
      result.status = FrameStatus::kTrackedOnly;
    }
  }

  std::swap(previous_pyramid_, current_pyramid_);
  previous_pixels_ = current_pixels_;
  working_image_.release();  // may alias the caller's image
  has_previous_image_ = true;
  previous_timestamp_ = timestamp;
  return result;
}

bool FeatureTracker::maySkipImage() const {
  return !params_.track_every_image && published_motion_px_ <= kMaxSkippingMotion;
}

void FeatureTracker::measurePublishedMotion() {
  motion_px_.clear();
  for (size_t i = 0; i < ids_.size(); ++i) {
    if (track_lengths_[i] > 1) {
      const cv::Point2f step = current_pixels_[i] - published_pixels_[i];
      motion_px_.push_back(std::hypot(step.x, step.y));
    }
  }
  if (motion_px_.size() < kMinMotionSamples) {
    published_motion_px_ = std::numeric_limits<double>::infinity();
    return;
  }
  const auto nth = motion_px_.begin() + static_cast<std::ptrdiff_t>(0.9 * (motion_px_.size() - 1));
  std::nth_element(motion_px_.begin(), nth, motion_px_.end());
  published_motion_px_ = *nth;
}

void FeatureTracker::equalize(const cv::Mat& image) {
  // A 3x3 binomial blur first (sigma ~0.7 px): shot and read noise, raised by the camera's gain
  // in dim light and by CLAHE in low-contrast areas, otherwise makes corners of noise and pulls
  // the optical flow; corners and edges survive it. On the rendered hard images the ATE of a
  // 30 s MH_01 cut halved, clean bags unchanged (docs/benchmarks.md, "Feature tracker").
  cv::GaussianBlur(image, smoothed_, cv::Size(3, 3), 0, 0, cv::BORDER_REFLECT_101);
  if (params_.equalize) {
    clahe_.apply(smoothed_, equalized_);
    working_image_ = equalized_;
  } else {
    working_image_ = smoothed_;
  }
}

bool FeatureTracker::insideImage(const cv::Point2f& p) const {
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) return false;
  const int x = cvRound(p.x), y = cvRound(p.y);
  return x >= kBorder && x < params_.image_width - kBorder && y >= kBorder &&
         y < params_.image_height - kBorder;
}

void FeatureTracker::keepFeatures(const std::vector<uchar>& keep) {
  keepSelected(previous_pixels_, keep);
  keepSelected(current_pixels_, keep);
  keepSelected(ids_, keep);
  keepSelected(track_lengths_, keep);
  keepSelected(published_pixels_, keep);
  keepSelected(published_normalized_, keep);
  keepSelected(current_normalized_, keep);
}

void FeatureTracker::trackFromPreviousImage(FrameStats& stats) {
  if (previous_pixels_.empty()) {
    current_pixels_.clear();
    return;
  }
  // No error output: it is unused, and asking for it costs one more window pass per feature.
  cv::calcOpticalFlowPyrLK(previous_pyramid_, current_pyramid_, previous_pixels_, current_pixels_,
                           flow_status_, cv::noArray(), cv::Size(kFlowWindow, kFlowWindow),
                           kFlowMaxLevel);
  const size_t n = previous_pixels_.size();
  keep_.assign(n, 0);
  for (size_t i = 0; i < n; ++i) keep_[i] = flow_status_[i] && insideImage(current_pixels_[i]);
  const size_t kept = static_cast<size_t>(std::count(keep_.begin(), keep_.end(), 1));
  stats.lost_in_tracking += static_cast<int>(n - kept);
  if (kept != n) keepFeatures(keep_);
  for (int& length : track_lengths_) ++length;
}

int FeatureTracker::liftCurrentFeatures(size_t first) {
  const size_t n = current_pixels_.size();
  keep_.assign(n, 1);
  int failed = 0;
  for (size_t i = first; i < n; ++i) {
    Eigen::Vector3d ray;
    params_.camera->liftProjective(
        Eigen::Vector2d(current_pixels_[i].x, current_pixels_[i].y), ray);
    if (!(ray.z() > kMinRayDepth) || !ray.allFinite()) {
      keep_[i] = 0;
      ++failed;
      continue;
    }
    current_normalized_[i] = ray.head<2>() / ray.z();
  }
  if (failed > 0) keepFeatures(keep_);
  return failed;
}

void FeatureTracker::rejectEpipolarOutliers(FrameStats& stats) {
  const int inliers =
      outlier_rejector_.findInliers(published_normalized_, current_normalized_, keep_);
  const int rejected = static_cast<int>(ids_.size()) - inliers;
  stats.rejected_by_fundamental += rejected;
  if (rejected > 0) keepFeatures(keep_);
}

void FeatureTracker::pruneByMinimumDistance(FrameStats& stats) {
  const cv::Size size(params_.image_width, params_.image_height);
  if (!params_.fisheye_mask.empty()) {
    params_.fisheye_mask.copyTo(mask_);
  } else {
    mask_.create(size, CV_8UC1);
    mask_.setTo(255);
  }
  const size_t n = ids_.size();
  if (n == 0) return;
  // Longest tracks claim their neighbourhood first (ties: older features, i.e. lower index).
  order_.resize(n);
  std::iota(order_.begin(), order_.end(), size_t{0});
  std::stable_sort(order_.begin(), order_.end(), [this](size_t a, size_t b) {
    return track_lengths_[a] > track_lengths_[b];
  });
  keep_.assign(n, 0);
  int removed = 0;
  for (size_t i : order_) {
    const cv::Point p(cvRound(current_pixels_[i].x), cvRound(current_pixels_[i].y));
    if (mask_.at<uchar>(p) == 0) {
      ++removed;
      continue;
    }
    keep_[i] = 1;
    cv::circle(mask_, p, params_.min_dist, cv::Scalar(0), cv::FILLED);
  }
  stats.removed_by_mask += removed;
  if (removed > 0) keepFeatures(keep_);
}

void FeatureTracker::detectNewFeatures(FrameStats& stats) {
  const int wanted = params_.max_cnt - static_cast<int>(ids_.size());
  if (wanted <= 0) return;
  detector_.detect(working_image_, mask_, wanted, new_corners_);
  for (const cv::Point2f& corner : new_corners_) {
    previous_pixels_.push_back(corner);
    current_pixels_.push_back(corner);
    ids_.push_back(next_id_++);
    track_lengths_.push_back(1);
    published_pixels_.push_back(corner);
    published_normalized_.push_back(Eigen::Vector2d::Zero());
    current_normalized_.push_back(Eigen::Vector2d::Zero());
  }
  stats.detected += static_cast<int>(new_corners_.size());
}

void FeatureTracker::fillPublishedFeatures(double timestamp, std::vector<Feature>& features) const {
  const double dt = timestamp - published_timestamp_;
  const size_t n = ids_.size();
  features.resize(n);
  for (size_t i = 0; i < n; ++i) {
    Feature& f = features[i];
    const bool is_new = track_lengths_[i] == 1;
    f.id = ids_[i];
    f.track_length = track_lengths_[i];
    f.pixel = current_pixels_[i];
    f.previous_pixel = is_new ? current_pixels_[i] : published_pixels_[i];
    f.normalized = Eigen::Vector3d(current_normalized_[i].x(), current_normalized_[i].y(), 1.0);
    f.velocity = is_new ? Eigen::Vector2d::Zero()
                        : Eigen::Vector2d((current_normalized_[i] - published_normalized_[i]) / dt);
  }
}

void FeatureTracker::rememberPublishedState(double timestamp) {
  published_pixels_ = current_pixels_;
  published_normalized_ = current_normalized_;
  published_timestamp_ = timestamp;
}

}  // namespace feature_tracker
