// Scaramuzza omnidirectional camera (model_type: SCARAMUZZA), the model of the OCamCalib toolbox
// (Scaramuzza, Martinelli, Siegwart, "A Toolbox for Easily Calibrating Omnidirectional Cameras",
// IROS 2006), for fisheye and catadioptric lenses up to and beyond 180 deg.
//
// OCamCalib's own conventions (calib_results.txt, the toolbox's cam2world/world2cam):
//  - an image point is (row, column); the centre is "xc yc" = (row, column) of the optical axis;
//  - a point (x', y') of the sensor plane maps to the pixel by the affine stretch
//      (row - xc, column - yc) = [c d; e 1] (x', y');
//  - its ray is (x', y', f(rho)), rho = |(x', y')|, f(rho) = a0 + a1 rho + a2 rho^2 + ... with
//    a1 = 0 as the toolbox fits it and a0 < 0: the scene in front of the lens has NEGATIVE z;
//  - the projection uses the fitted inverse polynomial rho = g(theta) = sum_i invpol_i theta^i,
//    theta = atan(z / |(x, y)|) in that frame (-pi/2 on the optical axis).
//
// This class uses the same formulas with the first image coordinate being u (column) and the
// second v (row), as the original VINS-Mono's (camodocal's) SCARAMUZZA model, whose YAML layout it
// reads. With the ray's z flipped the camera frame is the usual one (x right, y down, z forward):
//   (x, y) = [ac ad; ae 1]^-1 (u - cx, v - cy),   ray = (x, y, -f(rho)),  rho = |(x, y)|;
//   P -> theta = atan2(-Z, |(X, Y)|),  (x, y) = g(theta) (X, Y) / |(X, Y)|,
//        (u, v) = [ac ad; ae 1] (x, y) + (cx, cy).
// YAML: poly_parameters {p0..p4} = a0..a4; inv_poly_parameters {p0..p19} = invpol_0.. (fewer are
// fine, as the toolbox writes them; missing trailing ones are 0); affine_parameters {ac, ad, ae,
// cx, cy}: ac, ad, ae = c, d, e and cx, cy = the column and row of the centre, i.e. calib_results'
// yc and xc. The stretch then acts on (u, v) where the toolbox's acts on (row, column): the two
// agree exactly when c = 1 and to (c - 1) rho (< 1 px for |c - 1| < 1e-3) otherwise.
// Two deliberate differences from the original's code: (1) its lift used the offsets
// (u - cx, v - cy) before the inverse stretch as the ray's x and y; here lift and projection are
// exact inverses (up to the fit of g), so d and e matter consistently. (2) g(-pi/2), the fit's
// residual on the axis (~1e-3 px), makes the toolbox's projection jump by 2 g(-pi/2) across the
// axis, with a Jacobian that blows up next to it; within 1 deg of the axis it is faded out
// (rho = g(theta) - g(-pi/2) (1 - angle / 1 deg)^2), beyond that g is used unchanged.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "camera_model/camera.h"
#include "camera_model/config_file.h"

namespace camera_model {

struct ScaramuzzaParameters {
  static constexpr int kPolySize = 5;          // a0..a4
  static constexpr int kMaxInversePolySize = 20;

  std::string camera_name = "camera";
  int image_width = 0;
  int image_height = 0;
  // poly_parameters p0..p4: f(rho) = p0 + p1 rho + ... + p4 rho^4 (px), p0 < 0.
  std::array<double, kPolySize> poly{};
  // inv_poly_parameters p0..p(n-1), 1 <= n <= 20: rho = g(theta) (px, theta in rad).
  std::vector<double> inv_poly;
  // affine_parameters
  double ac = 1.0;
  double ad = 0.0;
  double ae = 0.0;
  double cx = 0.0;
  double cy = 0.0;

  // Reads the SCARAMUZZA keys of `config` and validates them.
  static ScaramuzzaParameters fromConfig(const ConfigFile& config);
  // Throws ConfigError("<source>: key '<key>': ...") on a non-positive size, a non-finite value,
  // p0 >= 0, no or more than 20 inverse coefficients or all of them zero, a singular or mirroring
  // affine matrix (ac - ad ae <= 1e-6), or an inverse polynomial that does not invert the forward
  // one to 1 px over the largest centred disc inside the image.
  void validate(const std::string& source) const;
};

class ScaramuzzaCamera : public Camera {
 public:
  // Validates `parameters` (throws ConfigError naming the offending key).
  explicit ScaramuzzaCamera(const ScaramuzzaParameters& parameters);

  const ScaramuzzaParameters& parameters() const { return parameters_; }

  ModelType modelType() const override { return ModelType::kScaramuzza; }
  const std::string& cameraName() const override { return parameters_.camera_name; }
  int imageWidth() const override { return parameters_.image_width; }
  int imageHeight() const override { return parameters_.image_height; }

  void liftSphere(const Eigen::Vector2d& p, Eigen::Vector3d& P) const override;
  // The ray scaled to z = 1 while it points forwards (< 90 deg off the axis), else the sphere point.
  void liftProjective(const Eigen::Vector2d& p, Eigen::Vector3d& P) const override;
  // Through the inverse polynomial g (a fit: its residual is the projection's error).
  void spaceToPlane(const Eigen::Vector3d& P, Eigen::Vector2d& p) const override;
  void spaceToPlane(const Eigen::Vector3d& P, Eigen::Vector2d& p,
                    Eigen::Matrix<double, 2, 3>& J) const override;
  void undistToPlane(const Eigen::Vector2d& p_u, Eigen::Vector2d& p) const override;
  std::string parametersToString() const override;

  // f(rho) of poly_parameters and g(theta) of inv_poly_parameters (OCamCalib's sign of theta).
  double forwardPolynomial(double rho) const;
  double inversePolynomial(double theta) const;

 private:
  // rho(theta) of the projection and d(rho)/d(theta): g, with its residual on the axis faded out.
  double sensorRadius(double theta, double& derivative) const;

  ScaramuzzaParameters parameters_;
  int inverse_size_ = 0;  // inv_poly without its trailing zeros
};

}  // namespace camera_model
