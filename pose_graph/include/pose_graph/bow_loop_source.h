// The bag-of-words place recognition (place_recognition/LoopDetector) as the graph's LoopSource.
#pragma once

#include <memory>
#include <mutex>
#include <string>

#include "pose_graph/loop_closure.h"
#include "pose_graph/place_recognition/loop_detector.h"
#include "pose_graph/pose_graph_params.h"

namespace pose_graph {

class BowLoopSource : public LoopSource {
 public:
  // Vocabulary file of support_files/ used by default.
  static constexpr const char* kVocabularyFile = "brief_k10L4.bin";

  // Loads params.support_files_path + kVocabularyFile; throws VocabularyError naming the file.
  explicit BowLoopSource(const PoseGraphParams& params);

  std::optional<LoopConstraint> addKeyframe(int index, const KeyframeInput& input,
                                            bool detect) override;
  void setExtrinsic(const Eigen::Matrix3d& R_bc, const Eigen::Vector3d& t_bc) override;
  cv::Mat keyframeImage(int index) const override;
  std::string vocabularyIdentity() const override { return vocabulary_identity_; }
  std::string placeData() const override;
  void replacePlaceData(const std::string& bytes, const std::string& path) override;
  void keepKeyframesBefore(int index) override;

  const LoopDetection& lastDetection() const { return last_detection_; }

 private:
  mutable std::mutex mutex_;  // the detector is not thread-safe; images are read from elsewhere
  std::unique_ptr<LoopDetector> detector_;
  LoopDetection last_detection_;
  std::string vocabulary_identity_;
};

}  // namespace pose_graph
