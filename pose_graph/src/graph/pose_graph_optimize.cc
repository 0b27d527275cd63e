// PoseGraph::optimize(): the 4-DOF solve over the loop-closed part of the graph and the drift
// correction derived from it.
#include <ceres/ceres.h>

#include <chrono>
#include <set>

#include "pose_graph/four_dof_factors.h"
#include "pose_graph/pose_graph.h"
#include "pose_graph/yaw_pitch_roll.h"

namespace pose_graph {

namespace {

// The optimized range, copied out of the graph so the solve runs without the lock.
struct Problem4Dof {
  int first_index = 0;
  std::vector<GraphKeyframe> keyframes;  // indices first_index .. current_index
  std::vector<double> yaw;               // one block per keyframe
  std::vector<Eigen::Vector3d> t;
  std::vector<bool> fixed;
};

FourDofEdgeMeasurement edgeFromVio(const GraphKeyframe& older, const GraphKeyframe& newer) {
  FourDofEdgeMeasurement m;
  const YawPitchRoll ypr_older = yawPitchRollOf(older.q_vio);
  m.relative_t = older.q_vio.conjugate() * (newer.p_vio - older.p_vio);
  m.relative_yaw = wrapAngle(yawOf(newer.q_vio) - ypr_older.yaw);
  m.pitch_i = ypr_older.pitch;
  m.roll_i = ypr_older.roll;
  return m;
}

FourDofEdgeMeasurement edgeFromLoop(const GraphKeyframe& old, const LoopEdge& loop) {
  FourDofEdgeMeasurement m;
  const YawPitchRoll ypr_old = yawPitchRollOf(old.q_vio);
  m.relative_t = loop.relative_t;
  m.relative_yaw = loop.relative_yaw;
  m.pitch_i = ypr_old.pitch;
  m.roll_i = ypr_old.roll;
  return m;
}

}  // namespace

OptimizationReport PoseGraph::optimize() {
  std::lock_guard<std::mutex> optimize_lock(optimize_mutex_);
  OptimizationReport report;
  Problem4Dof data;
  int current_index = -1;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (pending_current_index_ < 0 || earliest_loop_index_ < 0) return report;
    current_index = pending_current_index_;
    pending_current_index_ = -1;
    data.first_index = earliest_loop_index_;
    data.keyframes.assign(keyframes_.begin() + data.first_index,
                          keyframes_.begin() + current_index + 1);
    // Sequences in their own VIO frame have nothing tying them to the map: hold their first
    // keyframe in the range (the map's anchor is the oldest loop keyframe; sequence 0 is fixed).
    std::set<int> anchored;
    data.fixed.resize(data.keyframes.size(), false);
    for (size_t k = 0; k < data.keyframes.size(); ++k) {
      const GraphKeyframe& kf = data.keyframes[k];
      const bool unaligned = !sequences_.at(kf.sequence).aligned;
      data.fixed[k] = k == 0 || kf.sequence == 0 ||
                      (unaligned && anchored.insert(kf.sequence).second);
    }
  }
  const size_t n = data.keyframes.size();
  report.first_index = data.first_index;
  report.current_index = current_index;
  report.keyframes = static_cast<int>(n);

  // Warm start from the current corrected poses.
  data.yaw.resize(n);
  data.t.resize(n);
  for (size_t k = 0; k < n; ++k) {
    data.yaw[k] = yawOf(data.keyframes[k].q);
    data.t[k] = data.keyframes[k].p;
  }

  ceres::Problem problem;
  YawManifold* yaw_manifold = new YawManifold;  // shared by all yaw blocks, owned by the problem
  for (size_t k = 0; k < n; ++k) {
    problem.AddParameterBlock(&data.yaw[k], 1, yaw_manifold);
    problem.AddParameterBlock(data.t[k].data(), 3);
    if (data.fixed[k]) {
      problem.SetParameterBlockConstant(&data.yaw[k]);
      problem.SetParameterBlockConstant(data.t[k].data());
    }
  }
  ceres::LossFunction* loop_loss = nullptr;
  if (options_.loop_huber_delta > 0.0) loop_loss = new ceres::HuberLoss(options_.loop_huber_delta);
  if (options_.loop_edge_weight != 1.0) {
    loop_loss = new ceres::ScaledLoss(loop_loss, options_.loop_edge_weight, ceres::TAKE_OWNERSHIP);
  }
  bool loop_loss_used = false;
  for (size_t k = 0; k < n; ++k) {
    const GraphKeyframe& kf = data.keyframes[k];
    for (int back = 1; back <= options_.sequential_edges; ++back) {
      if (static_cast<int>(k) - back < 0) break;
      const size_t i = k - back;
      if (data.keyframes[i].sequence != kf.sequence) break;
      problem.AddResidualBlock(FourDofEdgeResidual::create(edgeFromVio(data.keyframes[i], kf)),
                               nullptr, &data.yaw[i], data.t[i].data(), &data.yaw[k],
                               data.t[k].data());
    }
    if (kf.has_loop && kf.loop.old_index >= data.first_index) {
      const size_t i = static_cast<size_t>(kf.loop.old_index - data.first_index);
      const FourDofEdgeMeasurement m = edgeFromLoop(data.keyframes[i], kf.loop);
      problem.AddResidualBlock(FourDofEdgeResidual::create(m), loop_loss, &data.yaw[i],
                               data.t[i].data(), &data.yaw[k], data.t[k].data());
      loop_loss_used = true;
      ++report.loop_edges;
    }
  }
  if (!loop_loss_used) delete loop_loss;  // the problem owns it only once a residual uses it

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver_options.max_num_iterations = options_.max_iterations;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  const auto start = std::chrono::steady_clock::now();
  ceres::Solve(solver_options, &problem, &summary);
  report.solve_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  report.ran = true;
  report.iterations = static_cast<int>(summary.iterations.size());
  report.initial_cost = summary.initial_cost;
  report.final_cost = summary.final_cost;

  std::lock_guard<std::mutex> lock(mutex_);
  for (size_t k = 0; k < n; ++k) {
    if (data.fixed[k]) continue;
    GraphKeyframe& kf = keyframes_[data.first_index + k];
    kf.p = data.t[k];
    kf.q = withYaw(kf.q_vio, data.yaw[k]);  // roll and pitch stay the VIO's
  }
  const GraphKeyframe& current = keyframes_[current_index];
  YawShift drift;
  drift.yaw = wrapAngle(yawOf(current.q) - yawOf(current.q_vio));
  drift.t = current.p - drift.rotation() * current.p_vio;
  if (current.sequence == current_sequence_) {
    drift_ = drift;
    // Keyframes that arrived during the solve follow the new correction.
    for (size_t i = current_index + 1; i < keyframes_.size(); ++i) {
      GraphKeyframe& kf = keyframes_[i];
      if (kf.sequence != current.sequence) continue;
      kf.p = drift_.apply(kf.p_vio);
      kf.q = drift_.apply(kf.q_vio);
    }
  }
  return report;
}

}  // namespace pose_graph
