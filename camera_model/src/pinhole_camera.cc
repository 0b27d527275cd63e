#include "camera_model/pinhole_camera.h"

#include <sstream>

#include "parameter_checks.h"

namespace camera_model {

PinholeParameters PinholeParameters::fromConfig(const ConfigFile& config) {
  const detail::CommonCameraKeys common = detail::readCommonCameraKeys(config);
  PinholeParameters params;
  params.camera_name = common.camera_name;
  params.image_width = common.image_width;
  params.image_height = common.image_height;
  detail::readRadtanKeys(config, params);
  params.fx = config.getNestedDouble("projection_parameters", "fx");
  params.fy = config.getNestedDouble("projection_parameters", "fy");
  params.cx = config.getNestedDouble("projection_parameters", "cx");
  params.cy = config.getNestedDouble("projection_parameters", "cy");
  params.validate(config.path());
  return params;
}

void PinholeParameters::validate(const std::string& source) const {
  detail::requireImageSize(source, image_width, image_height);
  detail::requireFiniteRadtan(source, *this);
  detail::requirePositive(source, "projection_parameters.fx", fx);
  detail::requirePositive(source, "projection_parameters.fy", fy);
  detail::requireFinite(source, "projection_parameters.cx", cx);
  detail::requireFinite(source, "projection_parameters.cy", cy);
}

PinholeCamera::PinholeCamera(const PinholeParameters& parameters)
    : parameters_(parameters),
      distortion_(parameters.k1, parameters.k2, parameters.p1, parameters.p2) {
  parameters_.validate("PinholeParameters");
}

void PinholeCamera::liftProjective(const Eigen::Vector2d& p, Eigen::Vector3d& P) const {
  const Eigen::Vector2d m_distorted((p.x() - parameters_.cx) / parameters_.fx,
                                    (p.y() - parameters_.cy) / parameters_.fy);
  const Eigen::Vector2d m = distortion_.undistort(m_distorted);
  P << m.x(), m.y(), 1.0;
}

void PinholeCamera::liftSphere(const Eigen::Vector2d& p, Eigen::Vector3d& P) const {
  liftProjective(p, P);
  P.normalize();
}

void PinholeCamera::undistToPlane(const Eigen::Vector2d& p_u, Eigen::Vector2d& p) const {
  const Eigen::Vector2d m_distorted = distortion_.distort(p_u);
  p << parameters_.fx * m_distorted.x() + parameters_.cx,
      parameters_.fy * m_distorted.y() + parameters_.cy;
}

void PinholeCamera::spaceToPlane(const Eigen::Vector3d& P, Eigen::Vector2d& p) const {
  undistToPlane(Eigen::Vector2d(P.x() / P.z(), P.y() / P.z()), p);
}

void PinholeCamera::spaceToPlane(const Eigen::Vector3d& P, Eigen::Vector2d& p,
                                 Eigen::Matrix<double, 2, 3>& J) const {
  const double inv_z = 1.0 / P.z();
  const Eigen::Vector2d m(P.x() * inv_z, P.y() * inv_z);
  Eigen::Matrix2d J_distortion;
  const Eigen::Vector2d m_distorted = distortion_.distort(m, J_distortion);
  p << parameters_.fx * m_distorted.x() + parameters_.cx,
      parameters_.fy * m_distorted.y() + parameters_.cy;
  // d(m)/d(P) of the perspective division.
  Eigen::Matrix<double, 2, 3> J_division;
  J_division << inv_z, 0.0, -m.x() * inv_z,
                0.0, inv_z, -m.y() * inv_z;
  J = J_distortion * J_division;
  J.row(0) *= parameters_.fx;
  J.row(1) *= parameters_.fy;
}

std::string PinholeCamera::parametersToString() const {
  std::ostringstream out;
  out.precision(10);
  const PinholeParameters& k = parameters_;
  out << "PINHOLE camera '" << k.camera_name << "', " << k.image_width << "x" << k.image_height
      << " px\n  focal (fx, fy) = (" << k.fx << ", " << k.fy << ") px, centre (cx, cy) = ("
      << k.cx << ", " << k.cy << ") px\n  radial-tangential distortion k1 k2 p1 p2 = " << k.k1
      << " " << k.k2 << " " << k.p1 << " " << k.p2 << "\n";
  return out.str();
}

}  // namespace camera_model
