// Parameters of the feature tracker, read from the VINS config (OpenCV-FileStorage YAML).
#pragma once

#include <camera_model/camera.h>

#include <opencv2/core.hpp>
#include <string>

namespace feature_tracker {

struct TrackerParams {
  std::string image_topic;  // topic of the camera images
  int max_cnt = 150;        // most features kept per image
  int min_dist = 30;        // least distance between two features (px)
  double freq = 10.0;       // publishing rate (Hz); 0 = every image
  // false: images that will not be published are skipped while the scene moves slowly (see
  // FeatureTracker::kMaxSkippingMotion); true: every image is tracked (the original's way).
  bool track_every_image = false;
  double f_threshold = 1.0; // fundamental-matrix RANSAC threshold (px at the virtual focal length)
  bool show_track = true;   // publish the image with the tracks drawn
  bool equalize = true;     // CLAHE before tracking
  bool fisheye = false;     // apply fisheye_mask
  int image_width = 0;
  int image_height = 0;
  camera_model::CameraConstPtr camera;  // undistortion model (any camera_model type)
  std::string fisheye_mask_path;        // the mask file read (<vins_folder>/config/...); empty if none
  cv::Mat fisheye_mask;                 // CV_8UC1, image size, 0 = never track; empty unless fisheye
  // When fisheye: where the mask came from (the file, or generated from the camera model because
  // the file is absent), one line for the node's / offline runner's log.
  std::string fisheye_mask_origin;
};

// Reads and validates every tracker key of `config_path` (plus the camera block of the same file).
// `vins_folder` is the folder holding config/fisheye_mask.jpg (read when fisheye: 1). Without
// that file (or without vins_folder) the mask is generated from the camera model's field of view
// (makeFieldOfViewMask); a mask file of another size than the images is an error.
// Throws camera_model::ConfigError naming the file and the offending key.
TrackerParams loadTrackerParams(const std::string& config_path,
                                const std::string& vins_folder = "");

}  // namespace feature_tracker
