#include "pose_graph/place_recognition/loop_detector.h"

#include "pose_graph/place_recognition/fast_corners.h"
#include "pose_graph/place_recognition/loop_verification.h"

#include <cmath>
#include <ctime>
#include <stdexcept>

namespace pose_graph {
namespace {

// CPU time of the calling thread: unlike wall time it does not grow when other jobs share the
// cores (OpenCV's worker threads, if any, are not counted).
struct Clock {
  using time_point = double;  // ms
  static time_point now() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
  }
};
double millisecondsSince(Clock::time_point start) { return Clock::now() - start; }

void validate(const LoopDetectorParams& p) {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("LoopDetectorParams: ") + what);
  };
  require(p.extra_corners >= 0, "extra_corners must be >= 0");
  require(p.recent_keyframes_excluded >= 0, "recent_keyframes_excluded must be >= 0");
  require(p.query_results >= 1, "query_results must be >= 1");
  require(p.min_best_score >= p.min_candidate_score, "min_best_score < min_candidate_score");
  require(p.max_hamming_distance > 0 && p.max_hamming_distance <= 257,
          "max_hamming_distance must be in (0, 257]");
  require(p.virtual_focal_length > 0 && p.fundamental_threshold > 0 &&
              p.pnp_reprojection_threshold > 0, "focal length and RANSAC thresholds must be > 0");
  require(p.fundamental_confidence > 0 && p.fundamental_confidence < 1 && p.pnp_confidence > 0 &&
              p.pnp_confidence < 1, "RANSAC confidences must be in (0, 1)");
  require(p.pnp_iterations >= 1, "pnp_iterations must be >= 1");
  require(p.min_loop_inliers >= 8, "min_loop_inliers must be >= 8 (fundamental matrix)");
  require(p.max_relative_yaw_deg > 0 && p.max_relative_translation > 0,
          "relative pose limits must be > 0");
}

int wordCountOf(const BinaryVocabulary* vocabulary) {
  if (!vocabulary || vocabulary->empty()) {
    throw std::invalid_argument("LoopDetector needs a loaded vocabulary");
  }
  return vocabulary->wordCount();
}

}  // namespace

LoopDetector::LoopDetector(std::shared_ptr<const BinaryVocabulary> vocabulary,
                           camera_model::CameraConstPtr camera, const Eigen::Matrix3d& R_bc,
                           const Eigen::Vector3d& t_bc, const LoopDetectorParams& params)
    : vocabulary_(std::move(vocabulary)),
      camera_(std::move(camera)),
      R_bc_(R_bc),
      t_bc_(t_bc),
      params_(params),
      brief_(params.brief),
      database_(wordCountOf(vocabulary_.get())) {
  if (!camera_) throw std::invalid_argument("LoopDetector needs a camera model");
  validate(params_);
}

void LoopDetector::setExtrinsic(const Eigen::Matrix3d& R_bc, const Eigen::Vector3d& t_bc) {
  R_bc_ = R_bc;
  t_bc_ = t_bc;
}

const PlaceKeyframe* LoopDetector::keyframe(int keyframe_index) const {
  const auto it = position_of_index_.find(keyframe_index);
  return it == position_of_index_.end() ? nullptr : &keyframes_[it->second];
}

void LoopDetector::requireIncreasingIndex(int keyframe_index) const {
  if (!keyframes_.empty() && keyframe_index <= keyframes_.back().index) {
    throw std::invalid_argument("LoopDetector: keyframe index " + std::to_string(keyframe_index) +
                                " after " + std::to_string(keyframes_.back().index) +
                                " (indices must increase)");
  }
}

void LoopDetector::append(PlaceKeyframe keyframe) {
  requireIncreasingIndex(keyframe.index);
  const int entry = database_.add(keyframe.bow);
  position_of_index_[keyframe.index] = entry;
  keyframes_.push_back(std::move(keyframe));
}

LoopDetection LoopDetector::addKeyframe(int keyframe_index, const KeyframeInput& input,
                                        bool detect_loop) {
  if (input.image.empty() || input.image.type() != CV_8UC1) {
    throw std::invalid_argument("LoopDetector::addKeyframe: keyframe " +
                                std::to_string(keyframe_index) + " needs a CV_8UC1 image");
  }
  requireIncreasingIndex(keyframe_index);
  LoopDetection detection;
  auto start = Clock::now();
  WindowDescription window;
  for (const KeyframePointObservation& point : input.points) {
    window.pixels.emplace_back(static_cast<float>(point.pixel.x()), static_cast<float>(point.pixel.y()));
  }
  PlaceKeyframe keyframe;
  keyframe.index = keyframe_index;
  keyframe.timestamp = input.timestamp;
  keyframe.keypoints = detectStrongestFastCorners(input.image, params_.fast_threshold, params_.extra_corners);
  // One BRIEF pass (one smoothing of the image) for the window points and the corners.
  std::vector<cv::Point2f> all_points = window.pixels;
  all_points.insert(all_points.end(), keyframe.keypoints.begin(), keyframe.keypoints.end());
  std::vector<BriefDescriptor> all_descriptors = brief_.compute(input.image, all_points);
  window.descriptors.assign(all_descriptors.begin(), all_descriptors.begin() + window.pixels.size());
  keyframe.descriptors.assign(all_descriptors.begin() + window.pixels.size(), all_descriptors.end());
  for (const cv::Point2f& p : keyframe.keypoints) {
    keyframe.keypoints_normalized.push_back(normalizedPoint(*camera_, p));
  }
  keyframe.bow = vocabulary_->transform(keyframe.descriptors);
  if (params_.save_image) keyframe.image = input.image.clone();
  detection.timings.describe_ms = millisecondsSince(start);

  start = Clock::now();
  const int candidate = detect_loop ? queryCandidate(keyframe.bow, &detection.candidate_score) : -1;
  append(std::move(keyframe));
  detection.timings.query_ms = millisecondsSince(start);

  if (candidate < 0) {
    detection.rejection = detect_loop ? "no candidate" : "detection off";
    return detection;
  }
  detection.candidate_index = keyframes_[candidate].index;
  start = Clock::now();
  verify(keyframes_[candidate], keyframe_index, input, window, detection);
  detection.timings.verify_ms = millisecondsSince(start);
  return detection;
}

int selectLoopCandidate(const std::vector<DatabaseMatch>& results, double min_best_score,
                        double min_candidate_score) {
  if (results.empty() || results[0].score <= min_best_score) return -1;
  bool supported = false;
  for (size_t i = 1; i < results.size(); ++i) {
    supported = supported || results[i].score > min_candidate_score;
  }
  if (!supported) return -1;
  int oldest = -1;
  for (size_t i = 0; i < results.size(); ++i) {
    if (results[i].score > min_candidate_score &&
        (oldest < 0 || results[i].entry < results[oldest].entry)) {
      oldest = static_cast<int>(i);
    }
  }
  return oldest;
}

int LoopDetector::queryCandidate(const BowVector& bow, double* score) const {
  const int max_entry = database_.size() - params_.recent_keyframes_excluded;
  if (max_entry <= 0) return -1;
  const std::vector<DatabaseMatch> results = database_.query(bow, params_.query_results, max_entry);
  const int chosen =
      selectLoopCandidate(results, params_.min_best_score, params_.min_candidate_score);
  if (chosen < 0) return -1;
  *score = results[chosen].score;
  return results[chosen].entry;
}

void LoopDetector::verify(const PlaceKeyframe& old, int current_index, const KeyframeInput& input,
                          const WindowDescription& window, LoopDetection& detection) const {
  std::vector<DescriptorMatch> matches =
      matchNearestDescriptors(window.descriptors, window.pixels, old.descriptors, old.keypoints,
                              params_.max_hamming_distance, params_.match_search_radius);
  detection.descriptor_matches = static_cast<int>(matches.size());
  if (detection.descriptor_matches < params_.min_loop_inliers) {
    detection.rejection = "too few descriptor matches";
    return;
  }

  std::vector<cv::Point2f> current_pixels, old_pixels;
  for (const DescriptorMatch& m : matches) {
    current_pixels.push_back(window.pixels[m.query]);
    old_pixels.push_back(old.keypoints[m.target]);
  }
  const std::vector<bool> inlier =
      fundamentalInliers(*camera_, current_pixels, old_pixels, params_.virtual_focal_length,
                         params_.fundamental_threshold, params_.fundamental_confidence);
  std::vector<DescriptorMatch> consistent;
  for (size_t i = 0; i < matches.size(); ++i) {
    if (inlier[i]) consistent.push_back(matches[i]);
  }
  detection.fundamental_inliers = static_cast<int>(consistent.size());
  if (detection.fundamental_inliers < params_.min_loop_inliers) {
    detection.rejection = "too few fundamental-matrix inliers";
    return;
  }

  std::vector<Eigen::Vector3d> points_w;
  std::vector<Eigen::Vector2d> old_observations;
  for (const DescriptorMatch& m : consistent) {
    points_w.push_back(input.points[m.query].world);
    old_observations.push_back(old.keypoints_normalized[m.target]);
  }
  const Eigen::Matrix3d R_w_cur = input.q_vio.normalized().toRotationMatrix();
  PnpSettings settings;
  settings.iterations = params_.pnp_iterations;
  settings.reprojection_threshold = params_.pnp_reprojection_threshold / params_.virtual_focal_length;
  settings.confidence = params_.pnp_confidence;
  const BodyPosePnpResult pnp =
      solveBodyPosePnpRansac(points_w, old_observations, R_w_cur, input.p_vio, R_bc_, t_bc_, settings);
  detection.pnp_inliers = pnp.success ? static_cast<int>(pnp.inliers.size()) : 0;
  if (detection.pnp_inliers < params_.min_loop_inliers) {
    detection.rejection = "too few PnP inliers";
    return;
  }

  // T_old_cur = T_w_old^-1 T_w_cur, both in the current VIO world.
  LoopConstraint loop;
  loop.current_index = current_index;
  loop.old_index = old.index;
  loop.relative_t = pnp.R_wb.transpose() * (input.p_vio - pnp.t_wb);
  loop.relative_q = Eigen::Quaterniond(pnp.R_wb.transpose() * R_w_cur).normalized();
  loop.relative_yaw = wrapAngle(yawOf(R_w_cur) - yawOf(pnp.R_wb));
  loop.inliers = detection.pnp_inliers;
  if (std::abs(loop.relative_yaw) >= params_.max_relative_yaw_deg * M_PI / 180.0) {
    detection.rejection = "relative yaw too large";
    return;
  }
  if (loop.relative_t.norm() >= params_.max_relative_translation) {
    detection.rejection = "relative translation too large";
    return;
  }
  for (int i : pnp.inliers) {
    loop.old_normalized.push_back(old_observations[i]);
    loop.current_feature_ids.push_back(input.points[consistent[i].query].feature_id);
  }
  detection.loop = std::move(loop);
}

}  // namespace pose_graph
