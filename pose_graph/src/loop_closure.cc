#include "pose_graph/loop_closure.h"

#include <filesystem>

#include "pose_graph/pose_graph_files.h"

namespace pose_graph {

LoopClosure::LoopClosure(const PoseGraphParams& params, PoseGraph* graph,
                         std::unique_ptr<LoopSource> source, int skip_first_keyframes)
    : params_(params),
      graph_(graph),
      source_(std::move(source)),
      skip_first_left_(skip_first_keyframes) {}

KeyframeOutcome LoopClosure::addKeyframe(int64_t stamp_ns, const KeyframeInput& input) {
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

void LoopClosure::save() const {
  std::error_code ec;
  std::filesystem::create_directories(params_.pose_graph_save_path, ec);
  if (ec) {
    throw PoseGraphFileError("cannot create '" + params_.pose_graph_save_path + "' (" +
                             ec.message() + ")");
  }
  savePoseGraph(params_.poseGraphFile(), graph_->keyframes());
  if (source_) source_->save(params_.pose_graph_save_path);
}

void LoopClosure::loadPrevious() {
  graph_->loadBaseMap(loadPoseGraph(params_.poseGraphFile()));
  if (source_) source_->load(params_.pose_graph_save_path);
}

}  // namespace pose_graph
