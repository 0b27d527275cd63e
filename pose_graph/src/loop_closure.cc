#include "pose_graph/loop_closure.h"

#include <filesystem>

#include "pose_graph/pose_graph_files.h"

namespace pose_graph {

LoopClosure::LoopClosure(const PoseGraphParams& params, PoseGraph* graph,
                         std::unique_ptr<LoopSource> source, int skip_first_keyframes)
    : params_(params),
      graph_(graph),
      source_(std::move(source)),
      skip_first_left_(skip_first_keyframes) {
  if (source_) identity_.vocabulary = source_->vocabularyIdentity();
  if (params_.camera) identity_.camera = describeCamera(*params_.camera);
}

KeyframeOutcome LoopClosure::addKeyframe(int64_t stamp_ns, const KeyframeInput& input) {
  std::lock_guard<std::mutex> lock(mutex_);
  KeyframeOutcome outcome;
  if (skip_first_left_ > 0) {
    --skip_first_left_;
    outcome.skipped_because = "one of the first keyframes";
    return outcome;
  }
  if (skip_counter_ < params_.skip_cnt) {
    ++skip_counter_;
    outcome.skipped_because = "skip_cnt";
    return outcome;
  }
  skip_counter_ = 0;
  if (has_last_position_ && (input.p_vio - last_position_).norm() <= params_.skip_dis &&
      params_.skip_dis > 0.0) {
    outcome.skipped_because = "skip_dis";
    return outcome;
  }
  has_last_position_ = true;
  last_position_ = input.p_vio;

  outcome.added = true;
  outcome.index = graph_->addKeyframe(stamp_ns, input.p_vio, input.q_vio);
  if (!source_) return outcome;
  std::optional<LoopConstraint> loop = source_->addKeyframe(outcome.index, input,
                                                            params_.loop_closure);
  if (!loop) return outcome;
  loop->current_index = outcome.index;
  if (graph_->addLoop(*loop, &outcome.loop_refused)) outcome.loop = std::move(loop);
  return outcome;
}

void LoopClosure::setExtrinsic(const Eigen::Matrix3d& R_bc, const Eigen::Vector3d& t_bc) {
  if (source_) source_->setExtrinsic(R_bc, t_bc);
}

PoseGraphMap LoopClosure::snapshot() const {
  std::lock_guard<std::mutex> lock(mutex_);
  PoseGraphMap map;
  map.identity = identity_;
  map.keyframes = graph_->keyframes();
  if (source_) map.place_data = source_->placeData();
  return map;
}

size_t LoopClosure::saveMap(const std::string& folder) const {
  const PoseGraphMap map = snapshot();
  pose_graph::saveMap(folder, map);
  return map.keyframes.size();
}

size_t LoopClosure::loadMap(const std::string& folder) {
  // Everything is read and checked before anything changes.
  const PoseGraphMap map = pose_graph::loadMap(folder);
  checkMapIdentity(map, identity_, folder);
  const std::string place_path = (std::filesystem::path(folder) / kMapPlaceFile).string();
  std::lock_guard<std::mutex> lock(mutex_);
  if (source_ && !map.place_data.empty()) {
    try {
      source_->replacePlaceData(map.place_data, place_path);
    } catch (const std::runtime_error& e) {
      throw PoseGraphFileError(e.what());
    }
  }
  // Cannot fail: pose_graph::loadMap checked the indices and loops loadBaseMap requires.
  graph_->loadBaseMap(map.keyframes);
  return map.keyframes.size();
}

void LoopClosure::resetSession() {
  std::lock_guard<std::mutex> lock(mutex_);
  graph_->dropSessions();
  if (source_) source_->keepKeyframesBefore(static_cast<int>(graph_->size()));
  has_last_position_ = false;
  skip_counter_ = 0;
}

}  // namespace pose_graph
