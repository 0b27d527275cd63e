// Camera models in the original VINS-Mono YAML format (OpenCV FileStorage, %YAML:1.0).
// ROS-free. Pixel coordinates are (u, v) with (0, 0) at the centre of the top-left pixel.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

namespace camera_model {

enum class ModelType { kPinhole, kKannalaBrandt, kMei, kScaramuzza };

// Parses "PINHOLE", "KANNALA_BRANDT", "MEI", "SCARAMUZZA" (the `model_type` values of the YAML
// files).
// Throws ConfigError for anything else.
ModelType modelTypeFromString(const std::string& name, const std::string& file_for_errors);
std::string modelTypeToString(ModelType type);

class Camera {
 public:
  virtual ~Camera() = default;

  virtual ModelType modelType() const = 0;
  virtual const std::string& cameraName() const = 0;
  virtual int imageWidth() const = 0;
  virtual int imageHeight() const = 0;

  // Pixel -> point on the unit sphere (|P| = 1), in the camera frame.
  virtual void liftSphere(const Eigen::Vector2d& p, Eigen::Vector3d& P) const = 0;
  // Pixel -> projective ray (x, y, z) in the camera frame, undistorted (iteratively where needed).
  // For PINHOLE, KANNALA_BRANDT and SCARAMUZZA z = 1 for points in front of the camera.
  // KANNALA_BRANDT and SCARAMUZZA pixels seeing 90 deg or more off the axis, and all MEI pixels,
  // give the unit-sphere point instead (any scale of the ray is valid input to spaceToPlane).
  // Allocation-free.
  virtual void liftProjective(const Eigen::Vector2d& p, Eigen::Vector3d& P) const = 0;
  // 3-D point in the camera frame -> distorted pixel.
  virtual void spaceToPlane(const Eigen::Vector3d& P, Eigen::Vector2d& p) const = 0;
  // Same, with the 2x3 Jacobian d(pixel)/d(P).
  virtual void spaceToPlane(const Eigen::Vector3d& P, Eigen::Vector2d& p,
                            Eigen::Matrix<double, 2, 3>& J) const = 0;
  // Undistorted normalized image point (x/z, y/z) -> distorted pixel.
  virtual void undistToPlane(const Eigen::Vector2d& p_u, Eigen::Vector2d& p) const = 0;

  // Human-readable parameter dump (for logs).
  virtual std::string parametersToString() const = 0;
};

using CameraPtr = std::shared_ptr<Camera>;
using CameraConstPtr = std::shared_ptr<const Camera>;

// Builds the camera model named by `model_type` in an OpenCV-FileStorage YAML file
// (a standalone camera file or a VINS config that carries the camera block).
// Throws ConfigError naming the file and key on a missing file, unknown model or missing/bad key.
CameraPtr loadCameraFromYaml(const std::string& path);

}  // namespace camera_model
