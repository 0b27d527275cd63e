// Feature bookkeeping of the sliding window (paper IV-A and VI): which window frames observe which
// feature, the keyframe decision by parallax, triangulation, the inverse depths the optimizer
// works on, and the shifts when a frame leaves the window.
//
// Window indices run 0 (oldest) .. kWindowSize (newest, see window_size.h). A feature's depth is
// the z coordinate of the feature in its FIRST observing camera (frame start_frame).
#pragma once

#include "vins_estimator/factor/lens_resolution.h"
#include "vins_estimator/measurements.h"
#include "vins_estimator/window_size.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <list>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <utility>
#include <vector>

namespace vins_estimator {

// A tracker measurement (FeatureMeasurement, measurements.h) as stored in the window, with the
// camera-IMU time offset the frame was added with (the td-aware projection factor needs it).
struct FeatureObservation : FeatureMeasurement {
  double td = 0.0;
  // The lens' LensResolution::unitRayJacobian at this ray when the visual residuals are weighted
  // per ray (FeatureManagerOptions::lens): computed once, used by every factor built on it.
  std::optional<Eigen::Matrix<double, 2, 3>> lens_jacobian;
};

enum class DepthStatus {
  kUnknown,  // not triangulated yet
  kOk,       // depth set by triangulation (or its fallback guess) or confirmed by the optimizer
  kFailed,   // the optimizer moved it behind the camera: removeFailures() drops it
};

struct FeatureTrack {
  int id = -1;
  int start_frame = 0;  // window index of observations[0]; observation k is in start_frame + k
  std::vector<FeatureObservation> observations;
  double depth = -1.0;  // in the first observing camera; meaningful unless kUnknown
  DepthStatus depth_status = DepthStatus::kUnknown;

  int endFrame() const { return start_frame + static_cast<int>(observations.size()) - 1; }
  bool observedIn(int frame) const { return frame >= start_frame && frame <= endFrame(); }
  const FeatureObservation& observationIn(int frame) const {
    return observations[frame - start_frame];
  }
};

// Camera pose in the world: X_world = R_wc * X_camera + p_wc.
struct CameraPose {
  Eigen::Matrix3d R_wc = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_wc = Eigen::Vector3d::Zero();

  // From the body pose (X_world = R_wb X_body + p_wb) and the extrinsic (X_body = R_bc X_c + t_bc).
  static CameraPose fromBody(const Eigen::Matrix3d& R_wb, const Eigen::Vector3d& p_wb,
                             const Eigen::Matrix3d& R_bc, const Eigen::Vector3d& t_bc) {
    return CameraPose{R_wb * R_bc, p_wb + R_wb * t_bc};
  }
};

// Camera poses of a whole window from its body poses (same length, index = window index).
std::vector<CameraPose> cameraPosesFromBody(const std::vector<Eigen::Matrix3d>& R_wb,
                                            const std::vector<Eigen::Vector3d>& p_wb,
                                            const Eigen::Matrix3d& R_bc,
                                            const Eigen::Vector3d& t_bc);

struct FeatureManagerOptions {
  // Mean parallax (normalized-plane units, i.e. keyframe_parallax px / focal_length) between the
  // 3rd and 2nd newest frames above which the 2nd newest frame is a keyframe.
  double min_parallax = 10.0 / 460.0;
  // A new frame with fewer tracked (already known) features than this makes a keyframe.
  int min_tracked_features = 20;
  double initial_depth = 5.0;  // m: used where triangulation is degenerate or behind the camera
  double min_depth = 0.1;      // m: triangulated depths below this are replaced by initial_depth
  // Set: each observation keeps the lens' Jacobian at its ray (the per-ray visual weights).
  std::shared_ptr<const LensResolution> lens;

  // Throws std::invalid_argument naming the bad field.
  void validate() const;
};

class FeatureManager {
 public:
  using PointPair = std::pair<Eigen::Vector3d, Eigen::Vector3d>;

  explicit FeatureManager(const FeatureManagerOptions& options = FeatureManagerOptions());

  // Camera->body rotation, used only to turn a gyro rotation into a camera rotation for the
  // parallax compensation (identity until set).
  void setExtrinsicRotation(const Eigen::Matrix3d& R_bc) { R_bc_ = R_bc; }

  // Adds the tracker's features of the frame at window index `frame_index` (0..kWindowSize) and
  // returns whether the 2nd newest frame (frame_index - 1) is a keyframe, i.e. whether the window
  // should marginalize its oldest frame (true) or drop the 2nd newest frame (false).
  //
  // Keyframe when: frame_index < 2 (the first frames are always kept); fewer than
  // min_tracked_features of `points` continue a known track (tracking degenerates); no feature is
  // seen in both frames frame_index - 2 and frame_index - 1; or the mean parallax of those
  // features between the two frames is >= min_parallax.
  //
  // Rotation compensation (paper IV-A: rotation alone makes parallax but no triangulable baseline):
  // when `gyro_rotation` is given it is the body rotation of frame frame_index - 1 relative to
  // frame frame_index - 2 (R_{b_{k-2} b_{k-1}}, e.g. the gyro preintegration's deltaQ of that
  // interval). The parallax is then measured after rotating each 2nd-newest observation into the
  // 3rd-newest camera with R_{c_{k-2} c_{k-1}} = R_bc^T R_{b_{k-2} b_{k-1}} R_bc, so only the
  // translation-induced part remains. Without it the raw image displacement is used.
  //
  // The points are taken in id order, whatever order the tracker published them in (new tracks
  // enter the window in that order); an id repeated in `points` counts once, with its last point.
  // Measurements with a non-finite value or z <= 0 are skipped, and so are ids whose track does
  // not end in frame_index - 1 (a track cannot have gaps); skippedMeasurementCount() reports
  // them. Throws std::invalid_argument when frame_index is outside 0..kWindowSize.
  bool addFeaturesCheckParallax(int frame_index, const std::vector<FeaturePoint>& points, double td,
                                const std::optional<Eigen::Quaterniond>& gyro_rotation =
                                    std::nullopt);

  // Normalized point pairs of the features seen in both frames (for five-point / hand-eye).
  std::vector<PointPair> getCorresponding(int frame_l, int frame_r) const;

  // Triangulates (DLT over all observations) every optimizable feature whose depth is unknown.
  // `cameras[k]` is the camera pose of window frame k; it must cover every observing frame
  // (throws std::invalid_argument otherwise). Depths below min_depth or degenerate solutions get
  // initial_depth. All such features end with status kOk, except, when min_parallax_angle > 0
  // (rad), those whose observing camera centres subtend less than it at the point (no baseline
  // yet, as at rest): they stay kUnknown and are left out of the optimization.
  void triangulate(const std::vector<CameraPose>& cameras, double min_parallax_angle = 0.0);

  // The optimizer's view: one inverse depth per optimizable feature, in the order of tracks().
  // A feature is optimizable when it has >= 2 observations and starts before kWindowSize - 2
  // (newer features have too little baseline yet), as the original.
  static bool isOptimizable(const FeatureTrack& track);
  int optimizableFeatureCount() const;
  Eigen::VectorXd inverseDepths() const;  // unknown depths read as 1 / initial_depth
  // Throws std::invalid_argument when the size differs from optimizableFeatureCount(). A
  // non-positive or non-finite inverse depth marks the feature kFailed.
  void setInverseDepths(const Eigen::VectorXd& inverse_depths);

  void clearDepths();                 // every feature back to kUnknown
  void scaleDepths(double factor);    // e.g. up-to-scale SfM depths -> metric (factor > 0)
  void removeFailures();              // drops kFailed features
  void removeOutliers(const std::set<int>& feature_ids);

  // The oldest frame (index 0) leaves the window, before any depth exists (initialization):
  // observations in frame 0 are erased, the other indices shift down by one.
  void removeOldestFrame();
  // The oldest frame is marginalized: as removeOldestFrame(), and a feature that lost its first
  // observation gets its depth transferred from the removed camera to its new first camera
  // (`removed_camera`, `new_first_camera`: poses of window frames 0 and 1 before the shift).
  // A transferred depth <= min_depth becomes initial_depth. Features left with a single
  // observation are dropped.
  void removeOldestFrameShiftDepths(const CameraPose& removed_camera,
                                    const CameraPose& new_first_camera);
  // The 2nd newest frame (newest_frame - 1) is dropped (non-keyframe); the newest frame takes its
  // index. Throws std::invalid_argument when newest_frame is outside 1..kWindowSize.
  void removeSecondNewestFrame(int newest_frame);

  // Forgets every track (estimator reset).
  void clear() {
    tracks_.clear();
    index_.clear();
    last_tracked_count_ = 0;
    last_mean_parallax_.reset();
  }

  const std::list<FeatureTrack>& tracks() const { return tracks_; }
  const FeatureTrack* findTrack(int feature_id) const;
  int trackCount() const { return static_cast<int>(tracks_.size()); }
  // Of the last added frame's features, how many continued a known track.
  int lastTrackedCount() const { return last_tracked_count_; }
  int skippedMeasurementCount() const { return skipped_measurement_count_; }
  // Mean parallax (normalized units) of the last keyframe decision; empty when it was decided
  // without one (first frames, too few tracks, no common feature).
  std::optional<double> lastMeanParallax() const { return last_mean_parallax_; }
  const FeatureManagerOptions& options() const { return options_; }

 private:
  double parallaxOf(const FeatureTrack& track, int frame_index,
                    const std::optional<Eigen::Matrix3d>& R_cam_older_newer) const;
  std::list<FeatureTrack>::iterator eraseTrack(std::list<FeatureTrack>::iterator it);

  FeatureManagerOptions options_;
  Eigen::Matrix3d R_bc_ = Eigen::Matrix3d::Identity();
  std::list<FeatureTrack> tracks_;
  std::map<int, std::list<FeatureTrack>::iterator> index_;  // id -> track
  std::vector<const FeaturePoint*> points_by_id_;  // addFeaturesCheckParallax's order (kept: no
                                                   // allocation per frame)
  int last_tracked_count_ = 0;
  int skipped_measurement_count_ = 0;
  std::optional<double> last_mean_parallax_;
};

}  // namespace vins_estimator
