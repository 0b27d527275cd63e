// What ties place recognition to the graph (ROS-free): every keyframe that passes the skip rules
// goes into the PoseGraph and to a LoopSource; a loop it verifies becomes a graph edge. The node
// then schedules the optimization (BackgroundOptimizer).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "pose_graph/keyframe_data.h"
#include "pose_graph/pose_graph.h"
#include "pose_graph/pose_graph_files.h"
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
  // The vocabulary keyframes are described with (describeVocabularyFile), for map headers.
  virtual std::string vocabularyIdentity() const = 0;
  // Place data of all keyframes (a map's place_keyframes.bin). replacePlaceData() replaces all
  // keyframes, or throws std::runtime_error naming `path` and changes nothing.
  virtual std::string placeData() const = 0;
  virtual void replacePlaceData(const std::string& bytes, const std::string& path) = 0;
  // Forgets the keyframes from `index` on (a dropped session).
  virtual void keepKeyframesBefore(int index) = 0;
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
  KeyframeOutcome addKeyframe(int64_t stamp_ns, const KeyframeInput& input);

  void setExtrinsic(const Eigen::Matrix3d& R_bc, const Eigen::Vector3d& t_bc);
  LoopSource* source() const { return source_.get(); }

  // What a map saved by this session is built with (its vocabulary and camera).
  const MapIdentity& identity() const { return identity_; }
  // The graph and the place data, consistent with each other (taken between two keyframes).
  PoseGraphMap snapshot() const;
  // snapshot() into `folder` (saveMap); returns the keyframe count. Throws PoseGraphFileError.
  size_t saveMap(const std::string& folder) const;
  // Replaces the graph and the place data by the map in `folder`, installed as the fixed base
  // map (sequence 0); later keyframes form a new session that a first loop into the map aligns.
  // All-or-nothing: on any error (PoseGraphFileError naming the file and the reason) nothing has
  // changed. Returns the keyframe count.
  size_t loadMap(const std::string& folder);
  // Drops the current session: every keyframe but the loaded base map (if any).
  void resetSession();

  // saveMap / loadMap of params.pose_graph_save_path (the shutdown save, load_previous_pose_graph).
  void save() const { saveMap(params_.pose_graph_save_path); }
  void loadPrevious() { loadMap(params_.pose_graph_save_path); }

 private:
  PoseGraphParams params_;
  MapIdentity identity_;
  // Keyframes, snapshots, loads and resets one at a time, so the graph and the place data agree.
  mutable std::mutex mutex_;
  PoseGraph* graph_;
  std::unique_ptr<LoopSource> source_;
  int skip_first_left_;
  int skip_counter_ = 0;
  bool has_last_position_ = false;
  Eigen::Vector3d last_position_ = Eigen::Vector3d::Zero();
};

}  // namespace pose_graph
