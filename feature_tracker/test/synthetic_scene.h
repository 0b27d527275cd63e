// Test helper: renders textured planes through a camera_model camera (ray casting), so tests know
// the true 3-D point and projection of every pixel. Planes may move (constant velocity per frame).
#pragma once

#include <camera_model/camera.h>

#include <Eigen/Core>
#include <limits>
#include <opencv2/core.hpp>
#include <vector>

namespace feature_tracker {
namespace testing {

struct TexturedPlane {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // world point at the texture centre
  Eigen::Vector3d axis_u = Eigen::Vector3d::UnitX(); // orthonormal in-plane axes (world)
  Eigen::Vector3d axis_v = Eigen::Vector3d::UnitY();
  // Half sizes (m) around `origin`; infinite planes repeat the texture mirrored.
  double half_u = std::numeric_limits<double>::infinity();
  double half_v = std::numeric_limits<double>::infinity();
  cv::Mat texture;  // CV_32F grey, 0..255
  double texels_per_metre = 100.0;
  Eigen::Vector3d velocity_per_frame = Eigen::Vector3d::Zero();  // world motion of the plane
};

// Camera-to-world pose: X_world = R_wc X_cam + t_wc.
struct CameraPose {
  Eigen::Matrix3d R_wc = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_wc = Eigen::Vector3d::Zero();
};

struct SurfaceHit {
  Eigen::Vector3d point;  // world, at the frame of the query
  int plane = -1;
};

class SyntheticScene {
 public:
  explicit SyntheticScene(camera_model::CameraConstPtr camera);

  int addPlane(const TexturedPlane& plane);

  // 8-bit grey image seen from `pose` at frame `frame` (planes moved by frame x velocity), with
  // Gaussian sensor noise of `noise_sigma` grey levels (seeded by the frame index).
  cv::Mat render(const CameraPose& pose, int frame, double noise_sigma = 0.0) const;

  // The nearest surface along the ray through `pixel`; false if the ray hits nothing.
  bool castPixel(const CameraPose& pose, int frame, const Eigen::Vector2d& pixel,
                 SurfaceHit& hit) const;
  // Pixel of a world point; false if behind the camera.
  bool project(const CameraPose& pose, const Eigen::Vector3d& point, Eigen::Vector2d& pixel) const;
  // True if the point (on `plane`, at `frame`) is the surface seen at its projection.
  bool isVisible(const CameraPose& pose, int frame, const Eigen::Vector3d& point, int plane,
                 Eigen::Vector2d& pixel) const;

 private:
  bool castRay(const CameraPose& pose, int frame, const Eigen::Vector3d& ray_cam,
               SurfaceHit& hit, double& intensity, bool want_intensity) const;

  camera_model::CameraConstPtr camera_;
  std::vector<TexturedPlane> planes_;
  std::vector<Eigen::Vector3d> pixel_rays_;  // camera-frame ray per pixel centre, row-major
};

// Bilinear sample of a CV_32F texture repeated with mirroring (seamless in all directions).
double sampleMirrored(const cv::Mat& texture, double x, double y);

}  // namespace testing
}  // namespace feature_tracker
