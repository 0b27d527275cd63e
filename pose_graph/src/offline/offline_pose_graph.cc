#include "offline/offline_pose_graph.h"

#include <time.h>

#include <algorithm>

#include "vins_estimator/offline/run_statistics.h"
#include "pose_graph/bow_loop_source.h"
#include "pose_graph/pose_graph_files.h"
#include "offline/keyframe_from_estimator.h"

namespace pose_graph {
namespace offline {

namespace {

constexpr size_t kRejectionsShown = 5;

// CPU time of the calling thread: the figure that does not depend on the other jobs' load.
double threadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

std::unique_ptr<LoopSource> makeLoopSource(const PoseGraphParams& params) {
  if (!params.loop_closure) return nullptr;
  return std::make_unique<BowLoopSource>(params);
}

void printTimes(const char* name, const std::vector<double>& samples_ms, std::FILE* out) {
  const vins_estimator::offline::TimingStats stats =
      vins_estimator::offline::summarizeTimes(samples_ms);
  std::fprintf(out, "  %s CPU ms: mean %.2f, median %.2f, p95 %.2f, max %.2f (%zu)\n", name,
               stats.mean_ms, stats.median_ms, stats.p95_ms, stats.max_ms, stats.count);
}

}  // namespace

OfflinePoseGraph::OfflinePoseGraph(const PoseGraphParams& params, const std::string& map_folder,
                                   std::FILE* log)
    : params_(params), log_(log), closure_(params, &graph_, makeLoopSource(params)) {
  const std::string folder = !map_folder.empty()                ? map_folder
                             : params.load_previous_pose_graph ? params.pose_graph_save_path
                                                               : std::string();
  if (folder.empty()) return;
  const size_t loaded = closure_.loadMap(folder);
  std::fprintf(log_, "[pose_graph_offline] loaded a map of %zu keyframes from %s\n", loaded,
               folder.c_str());
}

std::optional<vins_estimator::RelocalizationRequest> OfflinePoseGraph::addKeyframe(
    const vins_estimator::offline::KeyframeWithImage& keyframe) {
  ++stats_.keyframes_received;
  KeyframeInput input;
  std::string error;
  if (!keyframeInputFromEstimator(keyframe, &input, &error)) {
    if (++stats_.keyframes_rejected <= kRejectionsShown) {
      std::fprintf(log_, "[pose_graph_offline] keyframe at %.3f s skipped: %s\n",
                   keyframe.stamp_ns * 1e-9, error.c_str());
    }
    return std::nullopt;
  }
  // The node follows /vins_estimator/extrinsic the same way (once per frame).
  closure_.setExtrinsic(keyframe.R_bc, keyframe.t_bc);

  const double detection_start = threadCpuMs();
  const KeyframeOutcome outcome = closure_.addKeyframe(keyframe.stamp_ns, input);
  if (!outcome.added) return std::nullopt;
  stats_.detection_cpu_ms.push_back(threadCpuMs() - detection_start);
  ++stats_.keyframes_in_graph;
  if (const auto* bow = dynamic_cast<const BowLoopSource*>(closure_.source())) {
    const LoopDetection& detection = bow->lastDetection();
    if (detection.candidate_index >= 0) ++stats_.loop_candidates;
    if (detection.loop) {
      ++stats_.loops_verified;
    } else if (detection.candidate_index >= 0) {
      ++stats_.candidate_rejections[detection.rejection];
    }
  }
  if (!outcome.loop_refused.empty()) {
    std::fprintf(log_, "[pose_graph_offline] loop of keyframe %d refused: %s\n", outcome.index,
                 outcome.loop_refused.c_str());
  }
  if (!outcome.loop) return std::nullopt;
  ++stats_.loops_accepted;
  const LoopConstraint& loop = *outcome.loop;
  std::fprintf(log_, "[pose_graph_offline] loop %d -> %d (%d inliers)\n", loop.current_index,
               loop.old_index, loop.inliers);
  std::optional<vins_estimator::RelocalizationRequest> request;
  if (params_.fast_relocalization) {
    // As the node's match_points: the old keyframe's corrected pose before this loop's solve.
    const GraphKeyframe& old = graph_.keyframe(loop.old_index);
    request.emplace();
    request->timestamp = keyframe.stamp_ns * 1e-9;
    request->keyframe_index = loop.current_index;
    request->old_p = old.p;
    request->old_q = old.q;
    const size_t n = std::min(loop.old_normalized.size(), loop.current_feature_ids.size());
    for (size_t i = 0; i < n; ++i) {
      request->matches.push_back({loop.current_feature_ids[i], loop.old_normalized[i]});
    }
  }
  optimize();
  return request;
}

void OfflinePoseGraph::updateLoop(const vins_estimator::RelocalizationResult& result) {
  std::string why;
  if (!graph_.updateLoop(result.keyframe_index, result.relative_t, result.relative_q,
                         result.relative_yaw, &why)) {
    std::fprintf(log_, "[pose_graph_offline] relocalization of keyframe %d skipped: %s\n",
                 result.keyframe_index, why.c_str());
    return;
  }
  ++stats_.relocalizations;
  optimize();
}

void OfflinePoseGraph::optimize() {
  const double optimization_start = threadCpuMs();
  const OptimizationReport report = graph_.optimize();
  if (!report.ran) return;
  stats_.optimization_cpu_ms.push_back(threadCpuMs() - optimization_start);
  ++stats_.optimizations;
  std::fprintf(log_, "[pose_graph_offline] optimized keyframes %d..%d (%d loops, %d iterations)\n",
               report.first_index, report.current_index, report.loop_edges, report.iterations);
}

void OfflinePoseGraph::writeResult() const {
  writeLoopResultCsv(params_.result_csv, graph_.keyframes());
}

void OfflinePoseGraph::saveMap(const std::string& folder) const {
  const size_t saved = closure_.saveMap(folder);
  std::fprintf(log_, "[pose_graph_offline] saved a map of %zu keyframes to %s\n", saved,
               folder.c_str());
}

void printLoopSummary(const OfflineLoopStats& stats, std::FILE* out) {
  std::fprintf(out, "pose graph:\n");
  std::fprintf(out, "  keyframes: %zu received, %zu in the graph, %zu malformed\n",
               stats.keyframes_received, stats.keyframes_in_graph, stats.keyframes_rejected);
  std::fprintf(out, "  loops: %zu candidates, %zu verified, %zu accepted; %zu optimizations\n",
               stats.loop_candidates, stats.loops_verified, stats.loops_accepted,
               stats.optimizations);
  std::fprintf(out, "  relocalization: %zu loop edges refined by the estimator\n",
               stats.relocalizations);
  if (!stats.candidate_rejections.empty()) {
    std::fprintf(out, "  candidates refused:");
    const char* separator = " ";
    for (const auto& [reason, count] : stats.candidate_rejections) {
      std::fprintf(out, "%s%s %zu", separator, reason.c_str(), count);
      separator = ", ";
    }
    std::fprintf(out, "\n");
  }
  printTimes("detection per keyframe", stats.detection_cpu_ms, out);
  printTimes("optimization", stats.optimization_cpu_ms, out);
}

}  // namespace offline
}  // namespace pose_graph
