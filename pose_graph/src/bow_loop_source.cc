#include "pose_graph/bow_loop_source.h"

#include "pose_graph/pose_graph_files.h"

namespace pose_graph {

BowLoopSource::BowLoopSource(const PoseGraphParams& params) {
  const std::string vocabulary_path = params.support_files_path + kVocabularyFile;
  auto vocabulary = std::make_shared<const BinaryVocabulary>(BinaryVocabulary::load(vocabulary_path));
  vocabulary_identity_ = describeVocabularyFile(vocabulary_path);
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

std::string BowLoopSource::placeData() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return detector_->placeData();
}

void BowLoopSource::replacePlaceData(const std::string& bytes, const std::string& path) {
  std::lock_guard<std::mutex> lock(mutex_);
  detector_->replacePlaceData(bytes, path);
}

void BowLoopSource::keepKeyframesBefore(int index) {
  std::lock_guard<std::mutex> lock(mutex_);
  detector_->keepKeyframesBefore(index);
}

}  // namespace pose_graph
