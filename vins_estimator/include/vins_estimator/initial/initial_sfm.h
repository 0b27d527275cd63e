// Vision-only structure from motion over the frames of the window (paper V-A): an up-to-scale
// graph of camera poses and feature positions in the frame of a reference camera l (the paper's
// c0), the input of the visual-inertial alignment.
//
//  1. Reference frame l: the earliest frame with >= min_correspondences features shared with the
//     newest frame, a mean parallax >= min_reference_parallax_px (raw displacement at the virtual
//     focal length), and a five-point relative pose with enough inliers. Scale: |p_newest| = 1.
//  2. Triangulate the features of l and the newest frame; PnP (iterative, initialized with the
//     neighbour's pose; one that a few mistracks pull above max_pnp_rms_px is solved again by
//     RANSAC on its inliers, pnp_ransac_fallback) for frames l+1 .. newest-1, each followed by
//     triangulation with the newest frame; triangulate l with l+1 .. newest-1; PnP backwards
//     for l-1 .. 0, each followed by triangulation with l; finally (re-)triangulate every
//     feature from all its views.
//     A point is kept only when it lies in front of, and reprojects within
//     max_triangulation_error_px in, every view used.
//  3. Bundle adjustment (Ceres, analytic Jacobians, rotations on QuaternionRightManifold, Huber
//     loss): frame l fixed, the newest camera's position kept on the unit sphere around l
//     (removes exactly the 7-DOF similarity gauge).
//  4. Accepted when the inlier reprojection RMS <= max_final_rms_px and at most
//     max_outlier_ratio of the observations reproject beyond max_triangulation_error_px.
// Fails cleanly (success = false and a reason) when no reference frame qualifies, a PnP lacks
// points or diverges, or the adjusted reprojection error stays above max_final_rms_px.
#pragma once

#include "vins_estimator/initial/relative_pose.h"

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

namespace vins_estimator {

class FeatureManager;

struct SfmObservation {
  int frame = 0;                                    // window index
  Eigen::Vector2d point = Eigen::Vector2d::Zero();  // normalized (x, y)
};

struct SfmFeature {
  int id = -1;
  std::vector<SfmObservation> observations;  // increasing frames
};

// The window's tracks as SfM input (all features with >= 2 observations).
std::vector<SfmFeature> sfmFeaturesFrom(const FeatureManager& features);

struct SfmOptions {
  double focal_length = 460.0;  // virtual focal length: converts the px thresholds below
  int min_correspondences = 30;
  double min_reference_parallax_px = 30.0;
  RelativePoseOptions relative_pose;
  int min_pnp_points = 10;
  double max_pnp_rms_px = 5.0;  // a PnP whose inlier reprojection RMS exceeds this has failed
  // A PnP above max_pnp_rms_px is solved again by RANSAC (max_triangulation_error_px inliers);
  // accepted when at least half the points are inliers and their RMS is within max_pnp_rms_px.
  bool pnp_ransac_fallback = true;
  double max_triangulation_error_px = 3.0;
  double robust_loss_px = 3.0;  // Huber threshold of the bundle adjustment (0: plain squares)
  int ba_max_iterations = 50;
  double ba_max_time = 0.5;     // s (typically ~10 iterations, well under 0.1 s)
  double max_final_rms_px = 3.0;   // RMS of the inlier observations after the adjustment
  double max_outlier_ratio = 0.2;  // outliers: beyond max_triangulation_error_px after it

  void validate() const;  // throws std::invalid_argument naming the bad field
};

struct SfmResult {
  bool success = false;
  std::string reason;
  int reference_frame = -1;
  // Camera k in the reference camera frame: X_l = R_lc[k] X_ck + p_lc[k] (index = frame).
  std::vector<Eigen::Matrix3d> R_lc;
  std::vector<Eigen::Vector3d> p_lc;
  std::map<int, Eigen::Vector3d> points;  // feature id -> position in frame l (BA'd points only)
  int observation_count = 0;              // observations in the bundle adjustment
  int outlier_count = 0;                  // of those, beyond max_triangulation_error_px after it
  double initial_rms_px = 0.0;            // inlier reprojection RMS before / after the adjustment
  double final_rms_px = 0.0;
  bool ba_converged = false;  // Ceres converged (else it hit the iteration or time budget)
  int ba_iterations = 0;
};

// Camera pose from 2-D/3-D matches (OpenCV iterative PnP from a guess). Also usable by the
// estimator for frames outside the window.
struct PnpResult {
  bool success = false;
  std::string reason;
  Eigen::Matrix3d R_lc = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_lc = Eigen::Vector3d::Zero();
  double rms = 0.0;  // reprojection RMS, normalized units (over the inliers for RANSAC)
  int inliers = 0;   // RANSAC only
};
// RANSAC PnP (OpenCV, EPnP samples, then refined on the inliers from the guess): for a frame
// whose plain PnP a few mistracks pulled into a wrong minimum. `inlier_threshold` in normalized
// units; fails with fewer than min_points inliers.
PnpResult solvePnpRansacFromGuess(const std::vector<Eigen::Vector3d>& points_l,
                                  const std::vector<Eigen::Vector2d>& observations,
                                  const Eigen::Matrix3d& R_lc_guess,
                                  const Eigen::Vector3d& p_lc_guess, int min_points,
                                  double inlier_threshold);
PnpResult solvePnpFromGuess(const std::vector<Eigen::Vector3d>& points_l,
                            const std::vector<Eigen::Vector2d>& observations,
                            const Eigen::Matrix3d& R_lc_guess, const Eigen::Vector3d& p_lc_guess,
                            int min_points);

class InitialSfM {
 public:
  explicit InitialSfM(const SfmOptions& options = SfmOptions());

  // `frame_count` frames, indices 0 .. frame_count - 1 (the newest). Observations outside that
  // range or non-finite are ignored.
  SfmResult reconstruct(int frame_count, const std::vector<SfmFeature>& features) const;

  const SfmOptions& options() const { return options_; }

 private:
  SfmOptions options_;
};

}  // namespace vins_estimator
