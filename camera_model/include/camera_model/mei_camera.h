// Unified omnidirectional camera of C. Mei (model_type: MEI): the point is projected onto the unit
// sphere, then perspectively from a centre shifted by xi along the axis, then radial-tangential
// distortion and the generalized focal lengths gamma1, gamma2:
//   Xs = P / |P|,  m = (Xs.x, Xs.y) / (Xs.z + xi),  (u, v) = (gamma1, gamma2) * d(m) + (u0, v0).
// xi = 0 is the pinhole model; xi ~ 1 suits fisheye and catadioptric lenses.
#pragma once

#include <string>

#include "camera_model/camera.h"
#include "camera_model/config_file.h"
#include "camera_model/radtan_distortion.h"

namespace camera_model {

struct MeiParameters {
  std::string camera_name = "camera";
  int image_width = 0;
  int image_height = 0;
  // mirror_parameters
  double xi = 0.0;
  // distortion_parameters
  double k1 = 0.0;
  double k2 = 0.0;
  double p1 = 0.0;
  double p2 = 0.0;
  // projection_parameters
  double gamma1 = 0.0;
  double gamma2 = 0.0;
  double u0 = 0.0;
  double v0 = 0.0;

  // Reads the MEI keys of `config` and validates them.
  static MeiParameters fromConfig(const ConfigFile& config);
  // Throws ConfigError("<source>: key '<key>': ...") on a non-positive size or gamma, a negative
  // xi or a non-finite value.
  void validate(const std::string& source) const;
};

class MeiCamera : public Camera {
 public:
  // Validates `parameters` (throws ConfigError naming the offending key).
  explicit MeiCamera(const MeiParameters& parameters);

  const MeiParameters& parameters() const { return parameters_; }

  ModelType modelType() const override { return ModelType::kMei; }
  const std::string& cameraName() const override { return parameters_.camera_name; }
  int imageWidth() const override { return parameters_.image_width; }
  int imageHeight() const override { return parameters_.image_height; }

  void liftSphere(const Eigen::Vector2d& p, Eigen::Vector3d& P) const override;
  // Returns the unit-sphere point (a MEI ray may point backwards, so z = 1 is not always possible).
  void liftProjective(const Eigen::Vector2d& p, Eigen::Vector3d& P) const override;
  void spaceToPlane(const Eigen::Vector3d& P, Eigen::Vector2d& p) const override;
  void spaceToPlane(const Eigen::Vector3d& P, Eigen::Vector2d& p,
                    Eigen::Matrix<double, 2, 3>& J) const override;
  // p_u is the perspective normalized point (x/z, y/z) of a ray in front of the camera.
  void undistToPlane(const Eigen::Vector2d& p_u, Eigen::Vector2d& p) const override;
  std::string parametersToString() const override;

 private:
  MeiParameters parameters_;
  RadialTangentialDistortion distortion_;
};

}  // namespace camera_model
