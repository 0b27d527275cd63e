// The pose graph fed synchronously by the offline runner: each keyframe goes through loop
// detection, and after each accepted loop the 4-DOF optimization runs inline, so a run is
// deterministic (the node runs both on background threads). Not thread-safe: one thread (the
// runner's estimator thread) adds keyframes.
#pragma once

#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vins_estimator/offline/bag_runner.h"
#include "pose_graph/loop_closure.h"
#include "pose_graph/pose_graph.h"
#include "pose_graph/pose_graph_params.h"

namespace pose_graph {
namespace offline {

struct OfflineLoopStats {
  size_t keyframes_received = 0;   // from the estimator
  size_t keyframes_rejected = 0;   // malformed (the node would skip them too)
  size_t keyframes_in_graph = 0;   // after the skip rules (first 10, skip_cnt, skip_dis)
  size_t loop_candidates = 0;      // keyframes with a database candidate
  size_t loops_verified = 0;       // candidates that passed the geometric checks
  size_t loops_accepted = 0;       // loops the graph took (plausible relative pose)
  size_t optimizations = 0;
  size_t relocalizations = 0;      // loop edges refined by the estimator (fast_relocalization)
  std::map<std::string, size_t> candidate_rejections;  // per reason (LoopDetection::rejection)
  std::vector<double> detection_cpu_ms;     // per keyframe in the graph: description + loop search
  std::vector<double> optimization_cpu_ms;  // per optimization
};

class OfflinePoseGraph {
 public:
  // Loads the vocabulary when params.loop_closure (VocabularyError naming the file when missing)
  // and, as the fixed base map, the map in `map_folder` (--load-map) or else the previous graph
  // when params.load_previous_pose_graph. A map that cannot be loaded throws PoseGraphFileError
  // (a script asked for it: no silent empty map).
  explicit OfflinePoseGraph(const PoseGraphParams& params, const std::string& map_folder = "",
                            std::FILE* log = stderr);

  // Adds one keyframe; throws std::runtime_error only on internal errors. With
  // fast_relocalization, an accepted loop is returned as the estimator's relocalization request
  // (what the node sends on match_points).
  std::optional<vins_estimator::RelocalizationRequest> addKeyframe(
      const vins_estimator::offline::KeyframeWithImage& keyframe);

  // The estimator's refined loop (relo_relative_pose in the node): replaces the loop edge and
  // re-optimizes.
  void updateLoop(const vins_estimator::RelocalizationResult& result);

  // vins_result_loop.csv (params.result_csv), one line per keyframe. Throws PoseGraphFileError.
  void writeResult() const;
  // The whole graph and its place data as a map folder (--save-map). Throws PoseGraphFileError.
  void saveMap(const std::string& folder) const;

  const OfflineLoopStats& stats() const { return stats_; }
  const PoseGraph& graph() const { return graph_; }

 private:
  void optimize();

  PoseGraphParams params_;
  std::FILE* log_;
  PoseGraph graph_;
  LoopClosure closure_;
  OfflineLoopStats stats_;
};

// The summary lines of a run (keyframes, loops, CPU ms per keyframe / optimization).
void printLoopSummary(const OfflineLoopStats& stats, std::FILE* out);

}  // namespace offline
}  // namespace pose_graph
