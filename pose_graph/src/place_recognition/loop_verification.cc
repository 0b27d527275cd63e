#include "pose_graph/place_recognition/loop_verification.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <cmath>
#include <limits>

namespace pose_graph {

std::vector<DescriptorMatch> matchNearestDescriptors(
    const std::vector<BriefDescriptor>& query, const std::vector<cv::Point2f>& query_pixels,
    const std::vector<BriefDescriptor>& target, const std::vector<cv::Point2f>& target_pixels,
    int max_distance, double search_radius) {
  const bool use_radius = search_radius > 0.0;
  if (use_radius && (query_pixels.size() != query.size() || target_pixels.size() != target.size())) {
    throw std::invalid_argument("matchNearestDescriptors: a descriptor without its pixel");
  }
  const double radius_squared = search_radius * search_radius;
  std::vector<DescriptorMatch> matches;
  for (size_t q = 0; q < query.size(); ++q) {
    int best = -1;
    int best_distance = std::numeric_limits<int>::max();
    for (size_t t = 0; t < target.size(); ++t) {
      if (use_radius) {
        const cv::Point2f d = query_pixels[q] - target_pixels[t];
        if (d.x * d.x + d.y * d.y > radius_squared) continue;
      }
      const int distance = hammingDistance(query[q], target[t]);
      if (distance < best_distance) {
        best_distance = distance;
        best = static_cast<int>(t);
      }
    }
    if (best >= 0 && best_distance < max_distance) {
      matches.push_back({static_cast<int>(q), best, best_distance});
    }
  }
  return matches;
}

Eigen::Vector2d normalizedPoint(const camera_model::Camera& camera, const cv::Point2f& pixel) {
  Eigen::Vector3d ray;
  camera.liftProjective(Eigen::Vector2d(pixel.x, pixel.y), ray);
  return ray.head<2>() / ray.z();
}

std::vector<bool> fundamentalInliers(const camera_model::Camera& camera,
                                     const std::vector<cv::Point2f>& pixels_a,
                                     const std::vector<cv::Point2f>& pixels_b,
                                     double virtual_focal_length, double threshold_px,
                                     double confidence) {
  if (pixels_a.size() != pixels_b.size()) {
    throw std::invalid_argument("fundamentalInliers: pixel lists of different sizes");
  }
  std::vector<bool> inlier(pixels_a.size(), false);
  if (pixels_a.size() < 8) return inlier;
  const double cx = camera.imageWidth() / 2.0;
  const double cy = camera.imageHeight() / 2.0;
  auto virtualPixels = [&](const std::vector<cv::Point2f>& pixels) {
    std::vector<cv::Point2f> out;
    out.reserve(pixels.size());
    for (const cv::Point2f& p : pixels) {
      const Eigen::Vector2d n = normalizedPoint(camera, p);
      out.emplace_back(static_cast<float>(virtual_focal_length * n.x() + cx),
                       static_cast<float>(virtual_focal_length * n.y() + cy));
    }
    return out;
  };
  std::vector<uchar> status;
  const cv::Mat F = cv::findFundamentalMat(virtualPixels(pixels_a), virtualPixels(pixels_b),
                                           cv::FM_RANSAC, threshold_px, confidence, status);
  if (F.empty()) return inlier;
  for (size_t i = 0; i < status.size() && i < inlier.size(); ++i) inlier[i] = status[i] != 0;
  return inlier;
}

BodyPosePnpResult solveBodyPosePnpRansac(const std::vector<Eigen::Vector3d>& points_w,
                                         const std::vector<Eigen::Vector2d>& observations,
                                         const Eigen::Matrix3d& R_wb_guess,
                                         const Eigen::Vector3d& t_wb_guess,
                                         const Eigen::Matrix3d& R_bc, const Eigen::Vector3d& t_bc,
                                         const PnpSettings& settings) {
  BodyPosePnpResult result;
  if (points_w.size() != observations.size()) {
    throw std::invalid_argument("solveBodyPosePnpRansac: point and observation counts differ");
  }
  if (points_w.size() < 6) return result;
  std::vector<cv::Point3f> object;
  std::vector<cv::Point2f> image;
  for (size_t i = 0; i < points_w.size(); ++i) {
    object.emplace_back(points_w[i].x(), points_w[i].y(), points_w[i].z());
    image.emplace_back(observations[i].x(), observations[i].y());
  }
  // Guess as world -> camera for OpenCV.
  const Eigen::Matrix3d R_wc = R_wb_guess * R_bc;
  const Eigen::Vector3d t_wc = t_wb_guess + R_wb_guess * t_bc;
  const Eigen::Matrix3d R_c_w = R_wc.transpose();
  const Eigen::Vector3d t_c_w = -R_c_w * t_wc;
  cv::Mat R_cv, rvec, tvec;
  cv::eigen2cv(R_c_w, R_cv);
  cv::Rodrigues(R_cv, rvec);
  cv::eigen2cv(t_c_w, tvec);

  const cv::Mat K = cv::Mat::eye(3, 3, CV_64F);
  std::vector<int> inliers;
  const bool solved = cv::solvePnPRansac(object, image, K, cv::noArray(), rvec, tvec,
                                         /*useExtrinsicGuess=*/true, settings.iterations,
                                         static_cast<float>(settings.reprojection_threshold),
                                         settings.confidence, inliers, cv::SOLVEPNP_ITERATIVE);
  if (!solved) return result;
  cv::Rodrigues(rvec, R_cv);
  Eigen::Matrix3d R_c_w_solved;
  Eigen::Vector3d t_c_w_solved;
  cv::cv2eigen(R_cv, R_c_w_solved);
  cv::cv2eigen(tvec, t_c_w_solved);
  const Eigen::Matrix3d R_wc_solved = R_c_w_solved.transpose();
  const Eigen::Vector3d t_wc_solved = -R_wc_solved * t_c_w_solved;
  result.R_wb = R_wc_solved * R_bc.transpose();
  result.t_wb = t_wc_solved - result.R_wb * t_bc;
  result.inliers = std::move(inliers);
  result.success = result.R_wb.allFinite() && result.t_wb.allFinite();
  return result;
}

double yawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

double wrapAngle(double angle) {
  angle = std::fmod(angle + M_PI, 2.0 * M_PI);
  if (angle <= 0.0) angle += 2.0 * M_PI;
  return angle - M_PI;
}

}  // namespace pose_graph
