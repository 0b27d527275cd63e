// Keyframe store, loops and sequences of PoseGraph (the solve is in pose_graph_optimize.cc).
#include "pose_graph/pose_graph.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "pose_graph/yaw_pitch_roll.h"

namespace pose_graph {

Eigen::Matrix3d YawShift::rotation() const { return yawRotation(yaw); }

Eigen::Vector3d YawShift::apply(const Eigen::Vector3d& p) const { return rotation() * p + t; }

Eigen::Quaterniond YawShift::apply(const Eigen::Quaterniond& q) const {
  return (Eigen::Quaterniond(rotation()) * q).normalized();
}

PoseGraph::PoseGraph(const PoseGraphOptions& options) : options_(options) {
  // Without a base map the first session defines the map frame.
  sequences_[current_sequence_].aligned = true;
}

int PoseGraph::addKeyframe(int64_t stamp_ns, const Eigen::Vector3d& p_vio,
                           const Eigen::Quaterniond& q_vio) {
  std::lock_guard<std::mutex> lock(mutex_);
  const SequenceFrame& frame = sequences_[current_sequence_];
  GraphKeyframe kf;
  kf.index = static_cast<int>(keyframes_.size());
  kf.stamp_ns = stamp_ns;
  kf.sequence = current_sequence_;
  kf.p_vio = frame.vio_to_map.apply(p_vio);
  kf.q_vio = frame.vio_to_map.apply(q_vio.normalized());
  kf.p = drift_.apply(kf.p_vio);
  kf.q = drift_.apply(kf.q_vio);
  keyframes_.push_back(kf);
  return kf.index;
}

bool PoseGraph::addLoop(const LoopConstraint& loop, std::string* why) {
  auto refuse = [why](const std::string& reason) {
    if (why) *why = reason;
    return false;
  };
  if (!loop.relative_t.allFinite() || !loop.relative_q.coeffs().allFinite() ||
      !std::isfinite(loop.relative_yaw) || loop.relative_q.norm() < 1e-6) {
    return refuse("non-finite relative pose");
  }
  if (std::abs(wrapAngle(loop.relative_yaw)) > options_.max_loop_relative_yaw) {
    return refuse("relative yaw " + std::to_string(loop.relative_yaw) + " rad beyond the limit");
  }
  if (loop.relative_t.norm() > options_.max_loop_distance) {
    return refuse("relative distance " + std::to_string(loop.relative_t.norm()) +
                  " m beyond the limit");
  }
  std::lock_guard<std::mutex> lock(mutex_);
  const int n = static_cast<int>(keyframes_.size());
  if (loop.current_index < 0 || loop.current_index >= n) {
    return refuse("unknown current keyframe " + std::to_string(loop.current_index));
  }
  if (loop.old_index < 0 || loop.old_index >= loop.current_index) {
    return refuse("old keyframe " + std::to_string(loop.old_index) + " is not older than " +
                  std::to_string(loop.current_index));
  }
  GraphKeyframe& current = keyframes_[loop.current_index];
  const GraphKeyframe& old = keyframes_[loop.old_index];
  LoopEdge edge;
  edge.old_index = loop.old_index;
  edge.relative_t = loop.relative_t;
  edge.relative_q = loop.relative_q.normalized();
  edge.relative_yaw = wrapAngle(loop.relative_yaw);
  edge.inliers = loop.inliers;
  if (old.sequence == current.sequence) {
    const std::string gap = loopGapLocked(current, old, edge, old.index);
    if (!gap.empty()) return refuse(gap);
  } else if (const int joined = previousLoopIntoLocked(current, old.sequence); joined >= 0) {
    const std::string gap = loopGapLocked(current, old, edge, joined);
    if (!gap.empty()) return refuse("into session " + std::to_string(old.sequence) + ": " + gap);
  }
  current.has_loop = true;
  current.loop = edge;

  if (old.sequence != current.sequence && sequences_[old.sequence].aligned &&
      !sequences_[current.sequence].aligned) {
    alignSequenceLocked(current.sequence, current, old, edge);
  }
  if (earliest_loop_index_ < 0 || loop.old_index < earliest_loop_index_) {
    earliest_loop_index_ = loop.old_index;
  }
  pending_current_index_ = std::max(pending_current_index_, loop.current_index);
  if (why) why->clear();
  return true;
}

int PoseGraph::previousLoopIntoLocked(const GraphKeyframe& current, int sequence) const {
  for (int k = current.index - 1; k >= 0 && keyframes_[k].sequence == current.sequence; --k) {
    const GraphKeyframe& kf = keyframes_[k];
    if (kf.has_loop && keyframes_[kf.loop.old_index].sequence == sequence) return k;
  }
  return -1;
}

std::string PoseGraph::loopGapLocked(const GraphKeyframe& current, const GraphKeyframe& old,
                                     const LoopEdge& loop, int path_start) const {
  if (options_.max_loop_gap_base <= 0.0) return std::string();
  double travelled = 0.0;  // VIO path from keyframe path_start to the current one
  for (int k = current.index; k > path_start; --k) {
    travelled += (keyframes_[k].p_vio - keyframes_[k - 1].p_vio).norm();
  }
  const Eigen::Vector3d p_implied = old.p + old.q * loop.relative_t;
  const double gap = (p_implied - current.p).norm();
  const double yaw_gap_deg =
      std::abs(wrapAngle(yawOf(old.q) + loop.relative_yaw - yawOf(current.q))) * 180.0 / M_PI;
  const double allowed = options_.max_loop_gap_base + options_.max_loop_gap_per_metre * travelled;
  const double allowed_yaw_deg = options_.max_loop_yaw_gap_base_deg +
                                 options_.max_loop_yaw_gap_per_metre_deg * travelled;
  if (gap <= allowed && yaw_gap_deg <= allowed_yaw_deg) return std::string();
  char reason[200];
  std::snprintf(reason, sizeof(reason),
                "disagrees with the graph by %.2f m / %.1f deg after %.1f m of VIO path "
                "(allowed %.2f m / %.1f deg)",
                gap, yaw_gap_deg, travelled, allowed, allowed_yaw_deg);
  return reason;
}

// The loop puts the current keyframe at old * relative in the map; the yaw + translation that
// takes its VIO pose there moves the whole sequence (the original's map merge).
void PoseGraph::alignSequenceLocked(int sequence, const GraphKeyframe& current,
                                    const GraphKeyframe& old, const LoopEdge& loop) {
  const Eigen::Vector3d p_map = old.q * loop.relative_t + old.p;
  const Eigen::Quaterniond q_map = old.q * loop.relative_q;
  YawShift shift;
  shift.yaw = wrapAngle(yawOf(q_map) - yawOf(current.q_vio));
  shift.t = p_map - shift.rotation() * current.p_vio;
  for (GraphKeyframe& kf : keyframes_) {
    if (kf.sequence != sequence) continue;
    kf.p_vio = shift.apply(kf.p_vio);
    kf.q_vio = shift.apply(kf.q_vio);
    kf.p = kf.p_vio;
    kf.q = kf.q_vio;
  }
  SequenceFrame& frame = sequences_[sequence];
  frame.aligned = true;
  frame.vio_to_map.yaw = wrapAngle(shift.yaw + frame.vio_to_map.yaw);
  frame.vio_to_map.t = shift.rotation() * frame.vio_to_map.t + shift.t;
  if (sequence == current_sequence_) drift_ = YawShift();
}

bool PoseGraph::updateLoop(int current_index, const Eigen::Vector3d& relative_t,
                           const Eigen::Quaterniond& relative_q, double relative_yaw,
                           std::string* why) {
  LoopConstraint loop;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (current_index < 0 || current_index >= static_cast<int>(keyframes_.size()) ||
        !keyframes_[current_index].has_loop) {
      if (why) *why = "keyframe " + std::to_string(current_index) + " has no loop to update";
      return false;
    }
    loop.old_index = keyframes_[current_index].loop.old_index;
    loop.inliers = keyframes_[current_index].loop.inliers;
  }
  loop.current_index = current_index;
  loop.relative_t = relative_t;
  loop.relative_q = relative_q;
  loop.relative_yaw = relative_yaw;
  return addLoop(loop, why);
}

void PoseGraph::loadBaseMap(const std::vector<GraphKeyframe>& loaded) {
  // A running solve would write its result into the replaced keyframes: wait for it.
  std::lock_guard<std::mutex> optimize_lock(optimize_mutex_);
  std::lock_guard<std::mutex> lock(mutex_);
  for (size_t i = 0; i < loaded.size(); ++i) {
    const GraphKeyframe& kf = loaded[i];
    if (kf.index != static_cast<int>(i)) {
      throw std::invalid_argument("loadBaseMap: keyframe " + std::to_string(i) + " has index " +
                                  std::to_string(kf.index));
    }
    if (kf.has_loop && (kf.loop.old_index < 0 || kf.loop.old_index >= kf.index)) {
      throw std::invalid_argument("loadBaseMap: keyframe " + std::to_string(i) +
                                  " loops to keyframe " + std::to_string(kf.loop.old_index));
    }
  }
  installBaseMapLocked(loaded);
}

void PoseGraph::dropSessions() {
  std::lock_guard<std::mutex> optimize_lock(optimize_mutex_);
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<GraphKeyframe> base;
  for (const GraphKeyframe& kf : keyframes_) {
    if (kf.sequence == 0) base.push_back(kf);
  }
  installBaseMapLocked(base);
}

void PoseGraph::installBaseMapLocked(const std::vector<GraphKeyframe>& loaded) {
  keyframes_ = loaded;
  earliest_loop_index_ = -1;
  pending_current_index_ = -1;
  drift_ = YawShift();
  sequences_.clear();
  current_sequence_ = 1;
  if (keyframes_.empty()) {
    sequences_[current_sequence_].aligned = true;  // no map: as constructed
    return;
  }
  for (GraphKeyframe& kf : keyframes_) {
    kf.sequence = 0;
    if (kf.has_loop && (earliest_loop_index_ < 0 || kf.loop.old_index < earliest_loop_index_)) {
      earliest_loop_index_ = kf.loop.old_index;
    }
  }
  sequences_[0].aligned = true;
  sequences_[current_sequence_] = SequenceFrame();  // aligned by its first loop into the map
}

bool PoseGraph::optimizationPending() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return pending_current_index_ >= 0;
}

void PoseGraph::correct(const Eigen::Vector3d& p_vio, const Eigen::Quaterniond& q_vio,
                        Eigen::Vector3d* p, Eigen::Quaterniond* q) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const YawShift& to_map = sequences_.at(current_sequence_).vio_to_map;
  *p = drift_.apply(to_map.apply(p_vio));
  *q = drift_.apply(to_map.apply(q_vio.normalized()));
}

YawShift PoseGraph::drift() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return drift_;
}

int PoseGraph::currentSequence() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return current_sequence_;
}

int PoseGraph::earliestLoopIndex() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return earliest_loop_index_;
}

size_t PoseGraph::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return keyframes_.size();
}

GraphKeyframe PoseGraph::keyframe(int index) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return keyframes_.at(static_cast<size_t>(index));
}

std::vector<GraphKeyframe> PoseGraph::keyframes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return keyframes_;
}

}  // namespace pose_graph
