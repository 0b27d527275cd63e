// What ties place recognition to the graph (ROS-free): every keyframe that passes the skip rules
// goes into the PoseGraph and to a LoopSource; a loop it verifies becomes a graph edge. The node
// then schedules the optimization (BackgroundOptimizer).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>

#include "pose_graph/keyframe_data.h"
#include "pose_graph/pose_graph.h"
#include "pose_graph/pose_graph_params.h"

namespace pose_graph {

// Place recognition as the graph sees it (BowLoopSource is the bag-of-words one).
class LoopSource {
 public:
  virtual ~LoopSource() = default;
  // Describes keyframe `index` (increasing) and, when `detect`, returns a verified loop from it
  // to an older keyframe.
  virtual std::optional<LoopConstraint> addKeyframe(int index, const KeyframeInput& input,
                                                    bool detect) = 0;
  virtual void setExtrinsic(const Eigen::Matrix3d& R_bc, const Eigen::Vector3d& t_bc) = 0;
  // The stored grey image of keyframe `index`, empty when not kept (for match images).
  virtual cv::Mat keyframeImage(int index) const = 0;
  // Place data of all keyframes, next to the graph in `folder` (throw std::runtime_error).
  virtual void save(const std::string& folder) const = 0;
  virtual void load(const std::string& folder) = 0;
};

struct KeyframeOutcome {
  bool added = false;
  std::string skipped_because;  // when not added
  int index = -1;               // graph index when added
  std::optional<LoopConstraint> loop;  // a loop the graph accepted
  std::string loop_refused;            // why the graph refused a detected loop
};

class LoopClosure {
 public:
  // The original drops the first keyframes (the estimator just initialized).
  static constexpr int kSkipFirstKeyframes = 10;

  // `source` may be null (loop_closure 0): keyframes then only build the trajectory.
  LoopClosure(const PoseGraphParams& params, PoseGraph* graph, std::unique_ptr<LoopSource> source,
              int skip_first_keyframes = kSkipFirstKeyframes);

  // Applies skip_cnt / skip_dis, adds the keyframe (VIO pose of `input`) and looks for a loop.
  // Not thread-safe: one thread adds keyframes.
  KeyframeOutcome addKeyframe(int64_t stamp_ns, const KeyframeInput& input);

  void setExtrinsic(const Eigen::Matrix3d& R_bc, const Eigen::Vector3d& t_bc);
  LoopSource* source() const { return source_.get(); }

  // The graph (pose_graph.txt) and the place data into params.pose_graph_save_path.
  void save() const;
  // Installs the saved graph as the base map; the graph must be empty. Throws on errors.
  void loadPrevious();

 private:
  PoseGraphParams params_;
  PoseGraph* graph_;
  std::unique_ptr<LoopSource> source_;
  int skip_first_left_;
  int skip_counter_ = 0;
  bool has_last_position_ = false;
  Eigen::Vector3d last_position_ = Eigen::Vector3d::Zero();
};

}  // namespace pose_graph
