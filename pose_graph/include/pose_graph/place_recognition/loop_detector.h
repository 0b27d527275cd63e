// Loop detection for the pose graph (paper VII-A/B, the original's behaviour): every keyframe is
// described by BRIEF (window points + extra FAST corners), its bag of words is queried against
// the older keyframes, and a candidate is verified by descriptor matching, fundamental-matrix
// RANSAC and PnP RANSAC, giving a LoopConstraint T_old_cur. ROS-free; not thread-safe (one thread
// adds keyframes; the graph helper serializes calls).
#pragma once

#include "pose_graph/keyframe_data.h"
#include "pose_graph/place_recognition/binary_vocabulary.h"
#include "pose_graph/place_recognition/bow_database.h"
#include "pose_graph/place_recognition/brief_descriptor.h"

#include <camera_model/camera.h>

#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

namespace pose_graph {

struct LoopDetectorParams {
  // Description.
  int extra_corners = 500;  // FAST corners described besides the window points (paper: 500)
  int fast_threshold = 20;  // FAST intensity threshold (grey levels)
  BriefParams brief;        // must match the vocabulary's training (the defaults do)
  // Candidate: query the top `query_results` among all but the newest `recent_keyframes_excluded`
  // keyframes. Accepted when the best scores > min_best_score and at least one other result
  // > min_candidate_score (a neighbour supports it); the candidate is then the OLDEST result
  // scoring > min_candidate_score (the original's choice: the largest loop).
  int recent_keyframes_excluded = 50;
  int query_results = 4;
  double min_best_score = 0.05;
  double min_candidate_score = 0.015;
  // Verification.
  int max_hamming_distance = 80;        // descriptor match when below this (and the nearest)
  double match_search_radius = 0.0;     // px; 0 = the whole old image
  double virtual_focal_length = 460.0;  // px; RANSAC thresholds below are at this focal length
  double fundamental_threshold = 3.0;   // px
  double fundamental_confidence = 0.9;  // the original's; 0.99 doubles the RANSAC rounds
  int pnp_iterations = 100;
  double pnp_reprojection_threshold = 10.0;  // px
  double pnp_confidence = 0.99;
  int min_loop_inliers = 25;             // matches needed at every step (original MIN_LOOP_NUM)
  double max_relative_yaw_deg = 30.0;    // |yaw(T_w_cur) - yaw(T_w_old)|
  double max_relative_translation = 20.0;  // m, |relative_t|
  bool save_image = false;               // keep each keyframe's image (for match drawings)
};

// What is kept of a keyframe once described: its extra corners with descriptors and the bag of
// words, not the image (unless save_image).
struct PlaceKeyframe {
  int index = -1;
  double timestamp = 0.0;
  std::vector<cv::Point2f> keypoints;                 // extra FAST corners, distorted pixels
  std::vector<Eigen::Vector2d> keypoints_normalized;  // the same, undistorted normalized plane
  std::vector<BriefDescriptor> descriptors;           // of `keypoints`
  BowVector bow;                                      // of `descriptors`
  cv::Mat image;                                      // empty unless save_image
};

// CPU time of the calling thread per step (ms).
struct LoopDetectorTimings {
  double describe_ms = 0.0;  // FAST + BRIEF (window points and corners) + bag of words
  double query_ms = 0.0;     // database query and insertion
  double verify_ms = 0.0;    // matching, fundamental RANSAC, PnP RANSAC
};

// The outcome of one keyframe, with the figures of each step (for logs and tests).
struct LoopDetection {
  std::optional<LoopConstraint> loop;  // set when a loop was verified
  int candidate_index = -1;            // keyframe index of the database candidate, -1 if none
  double candidate_score = 0.0;
  int descriptor_matches = 0;
  int fundamental_inliers = 0;
  int pnp_inliers = 0;
  std::string rejection;  // why no loop ("" when found): "no candidate", "too few matches", ...
  LoopDetectorTimings timings;
};

// The original's candidate rule on database results (best first): the best must score above
// `min_best_score` and another result above `min_candidate_score`; then the oldest (smallest
// entry) result above `min_candidate_score` is the candidate. Returns its position in `results`,
// or -1.
int selectLoopCandidate(const std::vector<DatabaseMatch>& results, double min_best_score,
                        double min_candidate_score);

class LoopDetector {
 public:
  // R_bc, t_bc: camera pose in the body (IMU) frame.
  LoopDetector(std::shared_ptr<const BinaryVocabulary> vocabulary,
               camera_model::CameraConstPtr camera, const Eigen::Matrix3d& R_bc,
               const Eigen::Vector3d& t_bc, const LoopDetectorParams& params = LoopDetectorParams());

  // The estimator may refine the extrinsic online.
  void setExtrinsic(const Eigen::Matrix3d& R_bc, const Eigen::Vector3d& t_bc);

  // Describes the keyframe, looks for a loop to an older keyframe (when `detect_loop`), then adds
  // it to the database. `keyframe_index` must increase from call to call (the graph's index);
  // input.image must be CV_8UC1. The constraint's current_index is `keyframe_index`.
  LoopDetection addKeyframe(int keyframe_index, const KeyframeInput& input, bool detect_loop = true);

  const PlaceKeyframe* keyframe(int keyframe_index) const;  // nullptr when unknown
  int size() const { return static_cast<int>(keyframes_.size()); }
  const LoopDetectorParams& params() const { return params_; }

  // A map's place data (place_keyframes.bin): every keyframe's index, time, corners and
  // descriptors (the bags of words are recomputed on load). replacePlaceData() replaces all
  // keyframes, or throws std::runtime_error naming `path` and leaves the detector unchanged.
  std::string placeData() const;
  void replacePlaceData(const std::string& bytes, const std::string& path);
  // Forgets the keyframes from `keyframe_index` on (a dropped session).
  void keepKeyframesBefore(int keyframe_index);

 private:
  struct WindowDescription {
    std::vector<cv::Point2f> pixels;
    std::vector<BriefDescriptor> descriptors;
  };
  void requireIncreasingIndex(int keyframe_index) const;  // throws std::invalid_argument
  void append(PlaceKeyframe keyframe);
  void clear();
  int queryCandidate(const BowVector& bow, double* score) const;  // position or -1
  void verify(const PlaceKeyframe& old, int current_index, const KeyframeInput& input,
              const WindowDescription& window, LoopDetection& detection) const;

  std::shared_ptr<const BinaryVocabulary> vocabulary_;
  camera_model::CameraConstPtr camera_;
  Eigen::Matrix3d R_bc_;
  Eigen::Vector3d t_bc_;
  LoopDetectorParams params_;
  BriefExtractor brief_;
  BowDatabase database_;                         // entry = position in keyframes_
  std::vector<PlaceKeyframe> keyframes_;
  std::unordered_map<int, int> position_of_index_;
};

}  // namespace pose_graph
