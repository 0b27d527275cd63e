// The sliding-window visual-inertial estimator (paper sections V and VI): initialization,
// nonlinear optimization of a window of kWindowSize + 1 frames with IMU and visual factors,
// marginalization, failure detection. ROS-free: feed it synchronized measurements
// (MeasurementBuffer), read its state and outputs.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "vins_estimator/estimator_outputs.h"
#include "vins_estimator/estimator_params.h"
#include "vins_estimator/measurements.h"
#include "vins_estimator/relocalization.h"
#include "vins_estimator/state_layout.h"

namespace vins_estimator {

// Covariance of one frame's state in the IMU error-state order [dp, dtheta, dv, dba, dbg]
// (state_layout.h): dtheta right-multiplied (body frame), the rest in the world frame.
using StateCovariance = Eigen::Matrix<double, kImuStateSize, kImuStateSize>;

class Estimator {
 public:
  // Sees the newest frame's state as soon as its window solve passed failure detection, before
  // outlier rejection, marginalization and the other bookkeeping of process() (which do not
  // change that state): a caller that publishes it here does not wait for them.
  using SolvedCallback =
      std::function<void(const BodyState& newest, const std::optional<StateCovariance>&)>;

  explicit Estimator(const EstimatorParams& params);
  ~Estimator();
  Estimator(const Estimator&) = delete;
  Estimator& operator=(const Estimator&) = delete;

  // Integrates the IMU samples of `m` (which end at the frame's time + td) and processes its frame.
  FrameReport process(const SynchronizedMeasurement& m);
  void setSolvedCallback(SolvedCallback callback);

  // A loop the pose graph found for one of the published keyframes: used by the next solve if
  // that keyframe is still in the window (dropped otherwise); replaces an earlier pending one.
  void setRelocalization(const RelocalizationRequest& request);
  // Set when the last process() used a relocalization request.
  std::optional<RelocalizationResult> relocalization() const;

  // Back to the uninitialized state (keeps the parameters and the calibrated extrinsic/td).
  // When it was initialized, the last trusted state is kept and carried forward (IMU dead
  // reckoning, then holding still): the next initialization is placed in the same world frame
  // there, so the trajectory continues instead of restarting at a new origin.
  void reset();
  // The feature tracker restarted its tracks: forget the window's features and carry on with the
  // IMU until new ones are triangulated (a restart before initialization is a reset).
  void restartTracks();

  // The window is initialized (visual-inertial state).
  bool initialized() const;
  // There is a pose to publish for the newest frame: initialized(), or before that a start at
  // rest (publish_rest_pose: the pose at rest, then the state of a window started at rest).
  bool hasPose() const;
  // The newest frame's state (valid when hasPose()).
  BodyState latestState() const;
  // Its covariance: the window's marginal from the last window solve (unset before the first
  // solve, after a reset, or when the solve could not give one); before initialization that of
  // the pose from the rest.
  std::optional<StateCovariance> latestCovariance() const;
  // States of all frames currently in the window, oldest first.
  std::vector<BodyState> windowStates() const;
  // Triangulated features of the window in the world frame (the original's point_cloud).
  std::vector<Eigen::Vector3d> windowPoints() const;
  // Points whose first observation left the window with the last marginalization (history_cloud).
  std::vector<Eigen::Vector3d> marginalizedPoints() const;
  // Set when the last process() marginalized the oldest frame and the window is initialized.
  std::optional<KeyframeOutput> newKeyframe() const;

  Eigen::Matrix3d extrinsicRotation() const;     // R_bc
  Eigen::Vector3d extrinsicTranslation() const;  // t_bc
  double timeOffset() const;                      // td (s)
  // Before initialization: the visual-inertial alignment that decided the attempt the last
  // process() made, accepted or refused (unset when it made none or the alignment gave no scale).
  const std::optional<AlignmentCandidate>& lastAlignmentCandidate() const;
  const EstimatorParams& params() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vins_estimator
