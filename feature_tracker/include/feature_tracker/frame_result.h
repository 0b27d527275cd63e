// What the tracker reports for one image.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace feature_tracker {

enum class FrameStatus {
  kPublished,         // tracked and published: `features` holds the frame's features
  kTrackedOnly,       // tracked, not published (publishing rate limit)
  kSkipped,           // not published and not tracked: slow motion, the next published image
                      // is tracked from the last processed one directly
  kFirstFrame,        // first frame of a track: features detected and published, all new
                      // (velocity 0): the estimator's rest detection and window start here
  kRejectedEmpty,     // empty image, skipped
  kRejectedWrongSize, // not image_width x image_height, skipped
  kRejectedWrongType, // not 8-bit single channel, skipped
  kRejectedBadTimestamp,       // not a finite number, skipped
  kRejectedRepeatedTimestamp,  // same stamp as the previous image, skipped
  kRejectedOutOfOrder,         // slightly older than the previous image (<= the jump gap), skipped
};

const char* frameStatusName(FrameStatus status);
// True for the kRejected* statuses: the image was ignored and the tracker state is unchanged.
bool isRejected(FrameStatus status);
// True when `features` holds a frame to publish (kPublished, kFirstFrame).
bool isPublished(FrameStatus status);

struct Feature {
  int id = -1;
  int track_length = 0;                  // images this feature has been tracked in (1 = new)
  cv::Point2f pixel;                     // distorted pixel position in this image
  cv::Point2f previous_pixel;            // position at the previous published frame (= pixel if new)
  Eigen::Vector3d normalized = Eigen::Vector3d::UnitZ();  // (x, y, 1), undistorted
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();     // d(x, y)/dt since the previous
                                                          // published frame (0 if new), 1/s
};

// Feature counts through the stages of one image (for logs and tests).
struct FrameStats {
  int lost_in_tracking = 0;         // optical flow failed or left the image
  int failed_undistortion = 0;      // the camera model could not lift the pixel to a ray ahead
  int rejected_by_fundamental = 0;  // epipolar outliers
  int removed_by_mask = 0;          // too close to a longer-tracked feature, or fisheye-masked
  int detected = 0;                 // new corners
};

// Wall time (ms) of the stages of one image (for the benchmark's breakdown).
struct StageTimes {
  double equalize = 0.0;    // CLAHE
  double pyramid = 0.0;     // optical-flow pyramid of the new image
  double flow = 0.0;        // optical flow of the previous image's features
  double undistort = 0.0;   // lifting features to the normalized plane
  double ransac = 0.0;      // fundamental-matrix outlier rejection
  double mask = 0.0;        // minimum-distance mask
  double detect = 0.0;      // new corners
};

struct FrameResult {
  FrameStatus status = FrameStatus::kRejectedEmpty;
  bool restarted = false;   // stamps jumped back: a new stream, the estimator must restart too
  bool tracks_reset = false;  // after a forward gap in the stream the tracks restarted here; the
                              // stream goes on (the estimator bridges the gap with the IMU)
  double timestamp = 0.0;
  std::string message;      // why the image was rejected or tracking restarted
  std::vector<Feature> features;  // filled when isPublished(status)
  FrameStats stats;
  StageTimes times;
};

}  // namespace feature_tracker
