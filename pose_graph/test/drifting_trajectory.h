// A simulated multi-lap trajectory with a drifting VIO estimate and the true loop constraints
// between laps, for the pose-graph tests. Drift is what VIO really accumulates: a random walk of
// yaw and position increments (roll and pitch stay exact, as gravity observes them).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "pose_graph/keyframe_data.h"
#include "pose_graph/pose_graph.h"
#include "pose_graph/yaw_pitch_roll.h"

namespace pose_graph {
namespace testing {

struct Pose {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
};

struct DriftingTrajectory {
  std::vector<Pose> truth;
  std::vector<Pose> vio;
  int keyframes_per_lap = 0;
};

struct TrajectorySettings {
  int laps = 2;
  int keyframes_per_lap = 120;
  double radius = 5.0;              // m
  double lap_offset = 0.15;         // m: each lap runs this much further out (not the same line)
  double yaw_drift_sigma = 0.0002;  // rad per keyframe (random walk)
  double yaw_drift_bias = 0.0002;   // rad per keyframe: 1.4 deg per 31 m lap
  double position_drift_sigma = 0.001;  // m per axis per keyframe (0.26 m apart)
  unsigned seed = 7;
};

inline DriftingTrajectory makeDriftingTrajectory(const TrajectorySettings& s) {
  DriftingTrajectory out;
  out.keyframes_per_lap = s.keyframes_per_lap;
  const int n = s.laps * s.keyframes_per_lap;
  for (int k = 0; k < n; ++k) {
    const double angle = 2.0 * M_PI * k / s.keyframes_per_lap;
    const double r = s.radius + s.lap_offset * (k / s.keyframes_per_lap);
    Pose pose;
    pose.p = Eigen::Vector3d(r * std::cos(angle), r * std::sin(angle), 0.3 * std::sin(3 * angle));
    // Crosses +-pi every lap, just after a keyframe: drift carries later laps across the wrap.
    const double heading = wrapAngle(angle + M_PI / 2.0 - 0.01);
    pose.q = Eigen::Quaterniond(
        rotationFromYawPitchRoll(heading, 0.1 * std::sin(2 * angle), 0.05 * std::cos(angle)));
    out.truth.push_back(pose);
  }
  std::mt19937 rng(s.seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  double yaw_error = 0.0;
  out.vio.push_back(out.truth[0]);
  for (int k = 1; k < n; ++k) {
    const Eigen::Matrix3d R_error_before = yawRotation(yaw_error);
    const Eigen::Vector3d step = out.truth[k].p - out.truth[k - 1].p;
    Pose pose;
    pose.p = out.vio[k - 1].p + R_error_before * step +
             s.position_drift_sigma * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    yaw_error += s.yaw_drift_bias + s.yaw_drift_sigma * unit(rng);
    pose.q = Eigen::Quaterniond(yawRotation(yaw_error)) * out.truth[k].q;
    out.vio.push_back(pose);
  }
  return out;
}

// The true relative pose of keyframe `current` seen from keyframe `old`.
inline LoopConstraint trueLoop(const DriftingTrajectory& t, int current, int old) {
  LoopConstraint loop;
  loop.current_index = current;
  loop.old_index = old;
  const Pose& a = t.truth[old];
  const Pose& b = t.truth[current];
  loop.relative_t = a.q.conjugate() * (b.p - a.p);
  loop.relative_q = a.q.conjugate() * b.q;
  loop.relative_yaw = wrapAngle(yawOf(b.q) - yawOf(a.q));
  loop.inliers = 50;
  return loop;
}

inline void addVioKeyframes(const DriftingTrajectory& t, PoseGraph* graph) {
  for (size_t k = 0; k < t.vio.size(); ++k) {
    graph->addKeyframe(static_cast<int64_t>(1000000000LL + 100000000LL * k), t.vio[k].p,
                       t.vio[k].q);
  }
}

// Root-mean-square position error of `estimate` against the truth (no alignment: both start at
// the same pose).
inline double positionRmse(const std::vector<Pose>& truth, const std::vector<GraphKeyframe>& kfs,
                           bool use_vio = false) {
  double sum = 0.0;
  for (size_t k = 0; k < kfs.size(); ++k) {
    const Eigen::Vector3d& p = use_vio ? kfs[k].p_vio : kfs[k].p;
    sum += (p - truth[k].p).squaredNorm();
  }
  return std::sqrt(sum / kfs.size());
}

}  // namespace testing
}  // namespace pose_graph
