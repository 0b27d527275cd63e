#include "pose_graph/bow_loop_source.h"

namespace pose_graph {

BowLoopSource::BowLoopSource(const PoseGraphParams& params) {
  auto vocabulary = std::make_shared<const BinaryVocabulary>(
      BinaryVocabulary::load(params.support_files_path + kVocabularyFile));
  LoopDetectorParams detector_params;
  detector_params.save_image = params.save_image;
  detector_ = std::make_unique<LoopDetector>(vocabulary, params.camera, params.R_bc, params.t_bc,
                                             detector_params);
}

std::optional<LoopConstraint> BowLoopSource::addKeyframe(int index, const KeyframeInput& input,
                                                         bool detect) {
  std::lock_guard<std::mutex> lock(mutex_);
  last_detection_ = detector_->addKeyframe(index, input, detect);
  return last_detection_.loop;
}

void BowLoopSource::setExtrinsic(const Eigen::Matrix3d& R_bc, const Eigen::Vector3d& t_bc) {
  std::lock_guard<std::mutex> lock(mutex_);
  detector_->setExtrinsic(R_bc, t_bc);
}

cv::Mat BowLoopSource::keyframeImage(int index) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const PlaceKeyframe* keyframe = detector_->keyframe(index);
  return keyframe ? keyframe->image : cv::Mat();
}

void BowLoopSource::save(const std::string& folder) const {
  std::lock_guard<std::mutex> lock(mutex_);
  detector_->save(folder);
}

void BowLoopSource::load(const std::string& folder) {
  std::lock_guard<std::mutex> lock(mutex_);
  detector_->load(folder);
}

}  // namespace pose_graph
