// Files of the pose graph: the loop-corrected trajectory (vins_result_loop.csv, the original's
// format) and the saved graph (poses, sequences, loop edges) that a later session reloads.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "pose_graph/pose_graph.h"

namespace pose_graph {

class PoseGraphFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One line of vins_result_loop.csv: "t_ns,px,py,pz,qw,qx,qy,qz," (corrected pose, 5 decimals).
std::string formatLoopResultLine(const GraphKeyframe& keyframe);

// Rewrites `path` with one line per keyframe (through a temporary file renamed over `path`, so
// a reader never sees half a file). Throws PoseGraphFileError when it cannot be written.
void writeLoopResultCsv(const std::string& path, const std::vector<GraphKeyframe>& keyframes);

// Text format, one keyframe per line after a header (see pose_graph_files.cc). Throws
// PoseGraphFileError naming the file (and line) when it cannot be written / read / parsed.
void savePoseGraph(const std::string& path, const std::vector<GraphKeyframe>& keyframes);
std::vector<GraphKeyframe> loadPoseGraph(const std::string& path);

}  // namespace pose_graph
