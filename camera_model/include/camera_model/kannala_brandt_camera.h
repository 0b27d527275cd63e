// Kannala-Brandt generic/equidistant fisheye camera (model_type: KANNALA_BRANDT).
// A ray at angle theta from the optical axis lands at distorted radius
//   theta_d = theta (1 + k2 theta^2 + k3 theta^4 + k4 theta^6 + k5 theta^8)
// (normalized units), then u = mu theta_d cos(phi) + u0, v = mv theta_d sin(phi) + v0.
// Same as OpenCV's cv::fisheye with its k1..k4 = our k2..k5. Valid beyond 90 deg off the axis.
#pragma once

#include <string>

#include "camera_model/camera.h"
#include "camera_model/config_file.h"

namespace camera_model {

struct KannalaBrandtParameters {
  std::string camera_name = "camera";
  int image_width = 0;
  int image_height = 0;
  // projection_parameters
  double k2 = 0.0;
  double k3 = 0.0;
  double k4 = 0.0;
  double k5 = 0.0;
  double mu = 0.0;
  double mv = 0.0;
  double u0 = 0.0;
  double v0 = 0.0;

  // Reads the KANNALA_BRANDT keys of `config` and validates them.
  static KannalaBrandtParameters fromConfig(const ConfigFile& config);
  // Throws ConfigError("<source>: key '<key>': ...") on a non-positive size/focal length or a
  // non-finite value.
  void validate(const std::string& source) const;
};

class KannalaBrandtCamera : public Camera {
 public:
  // Validates `parameters` (throws ConfigError naming the offending key).
  explicit KannalaBrandtCamera(const KannalaBrandtParameters& parameters);

  const KannalaBrandtParameters& parameters() const { return parameters_; }

  ModelType modelType() const override { return ModelType::kKannalaBrandt; }
  const std::string& cameraName() const override { return parameters_.camera_name; }
  int imageWidth() const override { return parameters_.image_width; }
  int imageHeight() const override { return parameters_.image_height; }

  void liftSphere(const Eigen::Vector2d& p, Eigen::Vector3d& P) const override;
  // (tan(theta) cos(phi), tan(theta) sin(phi), 1) while theta < 90 deg, else the sphere point.
  void liftProjective(const Eigen::Vector2d& p, Eigen::Vector3d& P) const override;
  void spaceToPlane(const Eigen::Vector3d& P, Eigen::Vector2d& p) const override;
  void spaceToPlane(const Eigen::Vector3d& P, Eigen::Vector2d& p,
                    Eigen::Matrix<double, 2, 3>& J) const override;
  void undistToPlane(const Eigen::Vector2d& p_u, Eigen::Vector2d& p) const override;
  std::string parametersToString() const override;

  // theta_d(theta) and its derivative.
  double distortedRadius(double theta) const;
  double distortedRadiusDerivative(double theta) const;
  // Inverse of distortedRadius on [0, pi]: Newton with backtracking, to machine precision.
  double incidenceAngle(double distorted_radius) const;

 private:
  KannalaBrandtParameters parameters_;
};

}  // namespace camera_model
