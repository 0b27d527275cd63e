// Pinhole camera with radial-tangential distortion (model_type: PINHOLE), e.g. EuRoC cam0.
#pragma once

#include <string>

#include "camera_model/camera.h"
#include "camera_model/config_file.h"
#include "camera_model/radtan_distortion.h"

namespace camera_model {

struct PinholeParameters {
  std::string camera_name = "camera";
  int image_width = 0;
  int image_height = 0;
  // distortion_parameters
  double k1 = 0.0;
  double k2 = 0.0;
  double p1 = 0.0;
  double p2 = 0.0;
  // projection_parameters
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;

  // Reads the PINHOLE keys of `config` and validates them.
  static PinholeParameters fromConfig(const ConfigFile& config);
  // Throws ConfigError("<source>: key '<key>': ...") on a non-positive size/focal length or a
  // non-finite value.
  void validate(const std::string& source) const;
};

class PinholeCamera : public Camera {
 public:
  // Validates `parameters` (throws ConfigError naming the offending key).
  explicit PinholeCamera(const PinholeParameters& parameters);

  const PinholeParameters& parameters() const { return parameters_; }

  ModelType modelType() const override { return ModelType::kPinhole; }
  const std::string& cameraName() const override { return parameters_.camera_name; }
  int imageWidth() const override { return parameters_.image_width; }
  int imageHeight() const override { return parameters_.image_height; }

  void liftSphere(const Eigen::Vector2d& p, Eigen::Vector3d& P) const override;
  // Returns (x, y, 1) with (x, y) the undistorted normalized image point.
  void liftProjective(const Eigen::Vector2d& p, Eigen::Vector3d& P) const override;
  void spaceToPlane(const Eigen::Vector3d& P, Eigen::Vector2d& p) const override;
  void spaceToPlane(const Eigen::Vector3d& P, Eigen::Vector2d& p,
                    Eigen::Matrix<double, 2, 3>& J) const override;
  void undistToPlane(const Eigen::Vector2d& p_u, Eigen::Vector2d& p) const override;
  std::string parametersToString() const override;

 private:
  PinholeParameters parameters_;
  RadialTangentialDistortion distortion_;
};

}  // namespace camera_model
