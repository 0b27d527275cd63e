#include "vins_estimator/window_initializer.h"

#include "vins_estimator/initial/gravity_aligned_world.h"

#include <cmath>
#include <memory>

namespace vins_estimator {

WindowInitializer::WindowInitializer(const SfmOptions& sfm_options,
                                     const AlignmentOptions& alignment_options,
                                     const SfmTrailOptions& trail_options)
    : sfm_(sfm_options), alignment_options_(alignment_options), trail_(trail_options) {
  alignment_options_.validate();
}

InitializationResult WindowInitializer::initialize(SlidingWindow& window,
                                                   FeatureManager& features,
                                                   const Eigen::Matrix3d& R_bc,
                                                   const Eigen::Vector3d& t_bc) {
  InitializationResult result;
  const int frame_count = window.newest() + 1;

  const SfmResult sfm = sfm_.reconstruct(frame_count, sfmFeaturesFrom(features));
  if (!sfm.success) {
    result.reason = "vision-only SfM: " + sfm.reason;
    return result;
  }
  result.sfm_rms_px = sfm.final_rms_px;

  // Preintegrations are repropagated in place by the gyro-bias step: work on copies so that a
  // refused alignment leaves the window untouched.
  std::vector<std::unique_ptr<ImuPreintegration>> preintegrations(frame_count);
  std::vector<AlignmentFrame> frames(frame_count);
  for (int k = 0; k < frame_count; ++k) {
    if (k > 0) {
      const ImuPreintegration* p = window.preintegration(k);
      if (!p) {
        result.reason = "frame " + std::to_string(k) + " has no IMU preintegration";
        return result;
      }
      preintegrations[k] = std::make_unique<ImuPreintegration>(*p);
    }
    frames[k].R_c0_b = sfm.R_lc[k] * R_bc.transpose();
    frames[k].p_c0_c = sfm.p_lc[k];
    frames[k].preintegration = preintegrations[k].get();
  }
  std::vector<double> stamps(frame_count);
  for (int k = 0; k < frame_count; ++k) stamps[k] = window.frame(k).timestamp;
  trail_.record(stamps, frames);

  // The chain's frames share this SfM frame, so either alignment's scale applies to the window.
  const auto keepCandidate = [&](const AlignmentResult& a, int frames_before_window) {
    if (!(a.scale > 0.0)) return;
    AlignmentCandidate candidate;
    candidate.scale = a.scale;
    candidate.scale_relative_std = a.scale_relative_std;
    candidate.residual_rms = a.residual_rms;
    candidate.frames_before_window = frames_before_window;
    candidate.stamps = stamps;
    for (const AlignmentFrame& f : frames) {
      candidate.positions.push_back(a.scale * f.p_c0_c - f.R_c0_b * t_bc);
    }
    result.alignment_candidate = std::move(candidate);
  };
  AlignmentResult alignment = alignVisualInertial(frames, t_bc, alignment_options_);
  keepCandidate(alignment, 0);
  if (!alignment.success && alignment.scale_unobservable && trail_.framesBeforeWindow() > 0) {
    // The window's own second of motion is not enough: the span since earlier attempts is.
    std::vector<std::unique_ptr<ImuPreintegration>> chain_preintegrations;
    std::vector<AlignmentFrame> chain = trail_.chain(&chain_preintegrations);
    const AlignmentResult over_chain = alignVisualInertial(chain, t_bc, alignment_options_);
    keepCandidate(over_chain, trail_.framesBeforeWindow());
    if (!over_chain.success) {
      result.reason = "visual-inertial alignment: " + alignment.reason + "; over " +
                      std::to_string(trail_.spanBeforeWindow()) + " s more (" +
                      std::to_string(trail_.framesBeforeWindow()) +
                      " earlier frames): " + over_chain.reason;
      return result;
    }
    // The alignment's information is a sum over frame pairs, so the chain's scale information
    // less the window's is (to the marginals' approximation) what the earlier frames add.
    const double information_before =
        1.0 / (over_chain.scale_relative_std * over_chain.scale_relative_std) -
        1.0 / (alignment.scale_relative_std * alignment.scale_relative_std);
    if (over_chain.scale_relative_std > 0.0 && information_before > 0.0) {
      result.scale_std_before_window = 1.0 / std::sqrt(information_before);
    }
    alignment = over_chain;
    alignment.velocities_body.erase(alignment.velocities_body.begin(),
                                    alignment.velocities_body.end() - frame_count);
    result.frames_before_window = trail_.framesBeforeWindow();
    result.span_before_window = trail_.spanBeforeWindow();
  } else if (!alignment.success) {
    result.reason = "visual-inertial alignment: " + alignment.reason;
    if (alignment.scale_unobservable) {
      result.reason += " (no earlier frames: " + trail_.chainNote() + ")";
    }
    return result;
  }

  // Depths in the SfM frame (up to scale), from the SfM camera poses; scaled to metric below.
  std::vector<CameraPose> sfm_cameras(frame_count);
  for (int k = 0; k < frame_count; ++k) sfm_cameras[k] = CameraPose{sfm.R_lc[k], sfm.p_lc[k]};
  features.clearDepths();
  features.triangulate(sfm_cameras);
  const WorldWindow world = alignWindowToWorld(frames, alignment, t_bc, &features);

  for (int k = 0; k < frame_count; ++k) {
    BodyState& f = window.frame(k);
    f.R = world.R_wb[k];
    f.p = world.p_wb[k];
    f.v = world.v_wb[k];
    f.ba = alignment.accel_bias;
    f.bg = alignment.gyro_bias;
    if (k > 0) {
      preintegrations[k]->repropagate(alignment.accel_bias, alignment.gyro_bias);
      *window.preintegration(k) = *preintegrations[k];
    }
  }
  result.success = true;
  result.scale = alignment.scale;
  result.gyro_bias = alignment.gyro_bias;
  result.accel_bias = alignment.accel_bias;
  result.alignment_residual_rms = alignment.residual_rms;
  result.gravity_std_deg = alignment.gravity_std_deg;
  return result;
}

}  // namespace vins_estimator
