// The keyframe store and the 4-DOF pose graph (paper section VIII).
//
// Every keyframe keeps its VIO pose (drifting) and its corrected pose. Sequential edges join each
// keyframe to the previous `sequential_edges` keyframes of its sequence; a verified loop adds an
// edge to an older keyframe. optimize() solves x, y, z, yaw of all keyframes from the oldest loop
// keyframe (fixed) to the newest loop's current keyframe, then derives the drift correction
//   p_corr = R_drift p_vio + t_drift,  q_corr = R_drift q_vio   (R_drift a pure yaw)
// that moves later keyframes and the odometry into the corrected frame.
//
// Sequences (map reuse, section VIII-D): a loaded graph is sequence 0 and stays fixed; every new
// session is a new sequence with its own VIO frame until its first loop into an aligned sequence
// moves (yaw + translation) all its keyframes into the map frame.
//
// Thread-safe: all methods may be called from any thread; optimize() holds the lock only while
// copying the problem in and the result out, so keyframes can be added while it solves.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "pose_graph/keyframe_data.h"

namespace pose_graph {

// The geometric part of a LoopConstraint, as the graph keeps it.
struct LoopEdge {
  int old_index = -1;
  Eigen::Vector3d relative_t = Eigen::Vector3d::Zero();  // current position in the old frame
  Eigen::Quaterniond relative_q = Eigen::Quaterniond::Identity();
  double relative_yaw = 0.0;  // rad
  int inliers = 0;
};

struct GraphKeyframe {
  int index = -1;
  int64_t stamp_ns = 0;
  int sequence = 1;
  Eigen::Vector3d p_vio = Eigen::Vector3d::Zero();  // VIO pose (in the map frame once aligned)
  Eigen::Quaterniond q_vio = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // corrected pose
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  bool has_loop = false;
  LoopEdge loop;

  double timestamp() const { return static_cast<double>(stamp_ns) * 1e-9; }
};

// A yaw rotation and a translation: p' = R(yaw) p + t, q' = R(yaw) q.
struct YawShift {
  double yaw = 0.0;
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  Eigen::Matrix3d rotation() const;
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const;
  Eigen::Quaterniond apply(const Eigen::Quaterniond& q) const;
};

struct PoseGraphOptions {
  int sequential_edges = 4;        // edges to this many previous keyframes (the original's 4)
  double loop_huber_delta = 0.1;   // Huber loss of loop edges (residual norm); <= 0: plain squares
  // Information of a loop edge relative to a sequential one (the original weighs both 1). A loop's
  // relative pose is measured to ~1.5-3 cm (PnP on the window's points; median error on the five
  // simulated sequences), a sequential edge's, the VIO over a few keyframes, to a few mm: about
  // 1/10 of the information. With equal weights each loop's own error bent the trajectory, and
  // loop closure made V2_01 worse than the VIO (0.031 against 0.018 m).
  double loop_edge_weight = 0.1;
  int max_iterations = 10;
  // Loops whose relative pose is implausible are refused (the original's limits).
  double max_loop_relative_yaw = 30.0 * M_PI / 180.0;  // rad
  double max_loop_distance = 20.0;                     // m
  // A loop within one session must agree with the graph's current estimate up to the drift the
  // VIO can have gathered since the old keyframe: refused when the current keyframe's position
  // it implies is further from the estimate than base + per_metre * the VIO path travelled, or
  // its yaw further than base + per_metre (deg). Catches perceptual aliasing (a matching place
  // elsewhere) that passes the image checks. A loop into another session (a loaded map) is
  // checked the same way once the current session is joined to it, with the VIO path since the
  // session's previous loop into it. <= 0 base: no check.
  double max_loop_gap_base = 0.5;            // m
  double max_loop_gap_per_metre = 0.02;      // m per m travelled
  double max_loop_yaw_gap_base_deg = 10.0;   // deg
  double max_loop_yaw_gap_per_metre_deg = 0.05;  // deg per m travelled
};

struct OptimizationReport {
  bool ran = false;
  int current_index = -1;  // the newest loop's current keyframe (end of the optimized range)
  int first_index = -1;    // the oldest loop keyframe (start of the range, fixed)
  int keyframes = 0;
  int loop_edges = 0;
  int iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  double solve_seconds = 0.0;
};

class PoseGraph {
 public:
  explicit PoseGraph(const PoseGraphOptions& options = PoseGraphOptions());

  // Appends a keyframe of the current sequence; returns its index (0, 1, 2, ...). Its corrected
  // pose is the VIO pose moved by the sequence alignment and the current drift correction.
  int addKeyframe(int64_t stamp_ns, const Eigen::Vector3d& p_vio, const Eigen::Quaterniond& q_vio);

  // Attaches a verified loop to its current keyframe and schedules an optimization. Refused
  // (false, reason in `why`) for unknown indices, old_index >= current_index, non-finite values
  // or a relative pose beyond the options' limits.
  bool addLoop(const LoopConstraint& loop, std::string* why = nullptr);

  // Replaces the relative pose of the loop of keyframe `current_index` (relocalization refines
  // it in the estimator's window) and schedules an optimization. Same checks as addLoop; the
  // keyframe must have a loop already.
  bool updateLoop(int current_index, const Eigen::Vector3d& relative_t,
                  const Eigen::Quaterniond& relative_q, double relative_yaw,
                  std::string* why = nullptr);

  // Installs a saved graph as the fixed base map (sequence 0) in place of everything the graph
  // holds (after a running optimization ends); later keyframes are sequence 1. Keyframes must
  // have indices 0..n-1 in order and loops to older ones; throws std::invalid_argument otherwise
  // and leaves the graph unchanged.
  void loadBaseMap(const std::vector<GraphKeyframe>& keyframes);
  // Drops every keyframe that is not part of the base map (a reset of the current session).
  void dropSessions();

  bool optimizationPending() const;
  // Runs the 4-DOF optimization if a loop was added since the last run (synchronous).
  OptimizationReport optimize();

  // Map-frame pose of a VIO pose of the current sequence (odometry correction).
  void correct(const Eigen::Vector3d& p_vio, const Eigen::Quaterniond& q_vio, Eigen::Vector3d* p,
               Eigen::Quaterniond* q) const;
  YawShift drift() const;
  int currentSequence() const;
  int earliestLoopIndex() const;  // -1 before the first loop

  size_t size() const;
  GraphKeyframe keyframe(int index) const;  // throws std::out_of_range
  std::vector<GraphKeyframe> keyframes() const;  // a consistent snapshot

 private:
  struct SequenceFrame {
    bool aligned = false;  // its VIO poses are in the map frame
    YawShift vio_to_map;
  };

  void installBaseMapLocked(const std::vector<GraphKeyframe>& keyframes);
  void alignSequenceLocked(int sequence, const GraphKeyframe& current, const GraphKeyframe& old,
                           const LoopEdge& loop);
  // Why a loop disagrees with the graph beyond the drift the VIO can have gathered over its path
  // since keyframe `path_start` (empty when it agrees).
  std::string loopGapLocked(const GraphKeyframe& current, const GraphKeyframe& old,
                            const LoopEdge& loop, int path_start) const;
  // The newest keyframe of the current keyframe's session before it with a loop into `sequence`
  // (-1: none): until then the two sessions are not joined and a loop between them cannot be
  // checked against the graph.
  int previousLoopIntoLocked(const GraphKeyframe& current, int sequence) const;

  PoseGraphOptions options_;
  mutable std::mutex mutex_;
  std::mutex optimize_mutex_;  // one optimization at a time
  std::vector<GraphKeyframe> keyframes_;
  std::map<int, SequenceFrame> sequences_;
  int current_sequence_ = 1;
  int earliest_loop_index_ = -1;
  int pending_current_index_ = -1;  // newest loop's current keyframe not optimized yet
  YawShift drift_;
};

}  // namespace pose_graph
