// The frames that earlier initialization attempts reconstructed, kept after they left the
// window, for the visual-inertial alignment when one window holds too little acceleration to
// observe the scale (a fast but nearly constant-velocity start in flight).
//
// Each attempt's vision-only SfM is up to a similarity (scale, rotation, translation). Two
// attempts a few frames apart share most of their frames: the similarity between their SfM frames
// is fitted on the shared frames (rotation from their orientations, then scale and translation
// from their camera positions) and the older attempt's earlier frames are moved into the newer
// one's SfM frame. Together with the preintegrations that linked them, the chain is an alignment
// input over a longer span than the window: the scale's information grows with the span's
// acceleration, so the scale is observable seconds earlier than by waiting for one window with
// enough of it. A chain is only extended when the shared frames fit the similarity (a mistracked
// window's SfM does not), and the preintegrations must link the frames stamp to stamp.
#pragma once

#include "vins_estimator/imu_preintegration.h"
#include "vins_estimator/initial/visual_inertial_alignment.h"

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace vins_estimator {

struct SfmTrailOptions {
  // Span (s) kept before the newest window's first frame: the scale's information grows with
  // the span, the chained SfM's drift and the constant-bias assumption with it too.
  double max_span_before_window = 2.0;
  int min_shared_frames = 4;
  // Fit of the shared frames to one similarity: camera position residual RMS relative to the
  // RMS spread of the shared positions, and the largest orientation residual.
  double max_position_misfit = 0.05;
  double max_rotation_misfit_deg = 0.5;
  // A preintegration links two frames when its length matches their stamps' difference.
  double stamp_tolerance = 1e-3;  // s

  void validate() const;  // throws std::invalid_argument naming the bad field
};

class SfmTrail {
 public:
  explicit SfmTrail(const SfmTrailOptions& options = SfmTrailOptions());

  // One window's SfM, frames oldest first: stamps[k] and frames[k] (R_c0_b, p_c0_c in this
  // attempt's SfM frame; frames[k].preintegration from frame k - 1, copied here). Moves the kept
  // frames older than the window into this SfM frame, or starts a new chain from this window
  // when they cannot be chained (returns why in `chain_note`). Throws std::invalid_argument on
  // inputs of different lengths, a null preintegration after frame 0, or unordered stamps.
  void record(const std::vector<double>& stamps, const std::vector<AlignmentFrame>& frames);

  // Frames kept before the newest recorded window's first frame, oldest first.
  int framesBeforeWindow() const { return static_cast<int>(before_window_.size()); }
  double spanBeforeWindow() const;

  // The alignment input over the kept frames and the newest window (all in the newest SfM frame),
  // with fresh preintegration copies owned by `storage` (the alignment repropagates them).
  // Empty when nothing is kept before the window.
  std::vector<AlignmentFrame> chain(
      std::vector<std::unique_ptr<ImuPreintegration>>* storage) const;

  // Why the last record() started a new chain ("" when it extended the old one).
  const std::string& chainNote() const { return chain_note_; }

  void clear();

 private:
  struct Frame {
    double stamp = 0.0;
    Eigen::Matrix3d R_c0_b = Eigen::Matrix3d::Identity();
    Eigen::Vector3d p_c0_c = Eigen::Vector3d::Zero();
    std::unique_ptr<ImuPreintegration> preintegration;  // from the previous frame (null: none)
  };
  bool linked(const Frame& previous, const Frame& next) const;

  SfmTrailOptions options_;
  std::vector<Frame> before_window_;  // in the newest SfM frame
  std::vector<Frame> window_;         // the newest recorded window
  std::string chain_note_;
};

}  // namespace vins_estimator
