// The fisheye mask built from the camera model when config/fisheye_mask.jpg is absent.
#pragma once

#include <camera_model/camera.h>

#include <opencv2/core.hpp>

namespace feature_tracker {

struct FieldOfViewMaskOptions {
  // Rays further off the optical axis are masked (config key fisheye_mask_angle). The window's
  // residuals are bearing errors, but every feature travels as a point on the z = 1 plane, and
  // the tracker's fundamental-matrix check, the keyframe parallax and the estimator's outlier
  // test measure there: a ray at theta has its noise stretched 1 / cos^2(theta) times (8.5 at
  // 70 deg, 33 at 80 deg), and beyond 90 deg the plane is not reached at all. Measured on a
  // simulated TUM VI-like MH_01_easy (docs/benchmarks.md): 4-DOF ATE 0.036 m at 70 deg, 0.076 m
  // at 80, 0.070 at 89, 0.12 at 60.
  double max_angle_deg = 70.0;
  // A pixel whose lifted ray projects back more than this far away lies outside the model's
  // image circle (the inverse clamped to its rim): masked.
  double max_round_trip_px = 0.5;
  // Pixels this close to a masked pixel or to the image border are masked too, so corners are not
  // detected on the dark rim where the lens vignetting makes the gradients unreliable.
  int border_px = 5;
};

// CV_8UC1 of the camera's image size: 255 where a feature may be tracked (the lifted ray is finite,
// within max_angle_deg of the optical axis and consistent with the projection), 0 elsewhere.
cv::Mat makeFieldOfViewMask(const camera_model::Camera& camera,
                            const FieldOfViewMaskOptions& options = FieldOfViewMaskOptions());

}  // namespace feature_tracker
