// The geometric steps of loop verification (paper VII-B): BRIEF matching of the current
// keyframe's window points to an old keyframe's corners, 2-D-2-D fundamental-matrix RANSAC,
// 3-D-2-D PnP RANSAC giving the old keyframe's pose in the current VIO world.
#pragma once

#include "pose_graph/place_recognition/brief_descriptor.h"

#include <camera_model/camera.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <vector>

namespace pose_graph {

struct DescriptorMatch {
  int query = -1;   // index into the query descriptors (current window points)
  int target = -1;  // index into the target descriptors (old keyframe corners)
  int distance = 0; // Hamming
};

// For each query descriptor its nearest target (Hamming), kept when the distance is below
// `max_distance` and, with `search_radius` > 0, the target pixel lies within that radius (px).
std::vector<DescriptorMatch> matchNearestDescriptors(
    const std::vector<BriefDescriptor>& query, const std::vector<cv::Point2f>& query_pixels,
    const std::vector<BriefDescriptor>& target, const std::vector<cv::Point2f>& target_pixels,
    int max_distance, double search_radius);

// RANSAC fundamental-matrix inlier flags of pixel pairs, tested on undistorted points scaled to a
// virtual pinhole camera (focal `virtual_focal_length`, centre at the image centre) so that the
// threshold is in pixels whatever the model. All false below 8 pairs.
std::vector<bool> fundamentalInliers(const camera_model::Camera& camera,
                                     const std::vector<cv::Point2f>& pixels_a,
                                     const std::vector<cv::Point2f>& pixels_b,
                                     double virtual_focal_length, double threshold_px,
                                     double confidence);

// Undistorted normalized plane point (x/z, y/z) of a pixel.
Eigen::Vector2d normalizedPoint(const camera_model::Camera& camera, const cv::Point2f& pixel);

// A keyframe's body pose from PnP RANSAC, with the inlier matches.
struct BodyPosePnpResult {
  bool success = false;
  Eigen::Matrix3d R_wb = Eigen::Matrix3d::Identity();  // body pose of the observing keyframe
  Eigen::Vector3d t_wb = Eigen::Vector3d::Zero();
  std::vector<int> inliers;                              // indices into the inputs
};

struct PnpSettings {
  int iterations = 100;
  double reprojection_threshold = 10.0 / 460.0;  // on the normalized plane
  double confidence = 0.99;
};

// Body pose (in the points' world) of the keyframe that sees world points `points_w` at
// normalized plane points `observations`: cv::solvePnPRansac started from the guessed body pose
// R_wb_guess, t_wb_guess; camera-body extrinsic R_bc, t_bc (camera in body).
BodyPosePnpResult solveBodyPosePnpRansac(const std::vector<Eigen::Vector3d>& points_w,
                                         const std::vector<Eigen::Vector2d>& observations,
                                         const Eigen::Matrix3d& R_wb_guess,
                                         const Eigen::Vector3d& t_wb_guess,
                                         const Eigen::Matrix3d& R_bc, const Eigen::Vector3d& t_bc,
                                         const PnpSettings& settings);

// Yaw of a rotation in the original's yaw-pitch-roll convention: atan2(R(1,0), R(0,0)), rad.
double yawOf(const Eigen::Matrix3d& R);
// Wraps an angle to (-pi, pi].
double wrapAngle(double angle);

}  // namespace pose_graph
