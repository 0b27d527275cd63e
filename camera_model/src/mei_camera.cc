#include "camera_model/mei_camera.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "parameter_checks.h"

namespace camera_model {

MeiParameters MeiParameters::fromConfig(const ConfigFile& config) {
  const detail::CommonCameraKeys common = detail::readCommonCameraKeys(config);
  MeiParameters params;
  params.camera_name = common.camera_name;
  params.image_width = common.image_width;
  params.image_height = common.image_height;
  params.xi = config.getNestedDouble("mirror_parameters", "xi");
  detail::readRadtanKeys(config, params);
  params.gamma1 = config.getNestedDouble("projection_parameters", "gamma1");
  params.gamma2 = config.getNestedDouble("projection_parameters", "gamma2");
  params.u0 = config.getNestedDouble("projection_parameters", "u0");
  params.v0 = config.getNestedDouble("projection_parameters", "v0");
  params.validate(config.path());
  return params;
}

void MeiParameters::validate(const std::string& source) const {
  detail::requireImageSize(source, image_width, image_height);
  detail::requireNonNegative(source, "mirror_parameters.xi", xi);
  detail::requireFiniteRadtan(source, *this);
  detail::requirePositive(source, "projection_parameters.gamma1", gamma1);
  detail::requirePositive(source, "projection_parameters.gamma2", gamma2);
  detail::requireFinite(source, "projection_parameters.u0", u0);
  detail::requireFinite(source, "projection_parameters.v0", v0);
}

MeiCamera::MeiCamera(const MeiParameters& parameters)
    : parameters_(parameters),
      distortion_(parameters.k1, parameters.k2, parameters.p1, parameters.p2) {
  parameters_.validate("MeiParameters");
}

void MeiCamera::liftSphere(const Eigen::Vector2d& p, Eigen::Vector3d& P) const {
  const Eigen::Vector2d m_distorted((p.x() - parameters_.u0) / parameters_.gamma1,
                                    (p.y() - parameters_.v0) / parameters_.gamma2);
  const Eigen::Vector2d m = distortion_.undistort(m_distorted);
  // Invert m = Xs.xy / (Xs.z + xi) on the unit sphere: Xs = (lambda m, lambda - xi) with
  // lambda = (xi + sqrt(1 + (1 - xi^2) |m|^2)) / (1 + |m|^2), the root in front of the centre.
  const double xi = parameters_.xi;
  const double r2 = m.squaredNorm();
  // Negative only outside the model's image disc (xi > 1); clamp to its rim.
  const double discriminant = std::max(0.0, 1.0 + (1.0 - xi * xi) * r2);
  const double lambda = (xi + std::sqrt(discriminant)) / (1.0 + r2);
  P << lambda * m.x(), lambda * m.y(), lambda - xi;
  P.normalize();  // exact up to rounding; keeps |P| = 1 on the clamped rim too
}

void MeiCamera::liftProjective(const Eigen::Vector2d& p, Eigen::Vector3d& P) const {
  liftSphere(p, P);
}

void MeiCamera::undistToPlane(const Eigen::Vector2d& p_u, Eigen::Vector2d& p) const {
  spaceToPlane(Eigen::Vector3d(p_u.x(), p_u.y(), 1.0), p);
}

void MeiCamera::spaceToPlane(const Eigen::Vector3d& P, Eigen::Vector2d& p) const {
  const double denominator = P.z() + parameters_.xi * P.norm();
  const Eigen::Vector2d m_distorted =
      distortion_.distort(Eigen::Vector2d(P.x() / denominator, P.y() / denominator));
  p << parameters_.gamma1 * m_distorted.x() + parameters_.u0,
      parameters_.gamma2 * m_distorted.y() + parameters_.v0;
}

void MeiCamera::spaceToPlane(const Eigen::Vector3d& P, Eigen::Vector2d& p,
                             Eigen::Matrix<double, 2, 3>& J) const {
  const double xi = parameters_.xi;
  const double norm = P.norm();
  // m = (X, Y) / D with D = Z + xi |P|, dD/dP = xi P / |P| + (0, 0, 1).
  const double D = P.z() + xi * norm;
  const double inv_d = 1.0 / D;
  const Eigen::Vector2d m(P.x() * inv_d, P.y() * inv_d);
  Eigen::RowVector3d dD_dP = (xi / norm) * P.transpose();
  dD_dP(2) += 1.0;
  Eigen::Matrix<double, 2, 3> J_m;
  J_m.row(0) = -m.x() * inv_d * dD_dP;
  J_m.row(1) = -m.y() * inv_d * dD_dP;
  J_m(0, 0) += inv_d;
  J_m(1, 1) += inv_d;
  Eigen::Matrix2d J_distortion;
  const Eigen::Vector2d m_distorted = distortion_.distort(m, J_distortion);
  p << parameters_.gamma1 * m_distorted.x() + parameters_.u0,
      parameters_.gamma2 * m_distorted.y() + parameters_.v0;
  J = J_distortion * J_m;
  J.row(0) *= parameters_.gamma1;
  J.row(1) *= parameters_.gamma2;
}

std::string MeiCamera::parametersToString() const {
  std::ostringstream out;
  out.precision(10);
  const MeiParameters& k = parameters_;
  out << "MEI camera '" << k.camera_name << "', " << k.image_width << "x" << k.image_height
      << " px\n  sphere centre shift xi = " << k.xi << "\n  generalized focal (gamma1, gamma2) = ("
      << k.gamma1 << ", " << k.gamma2 << ") px, centre (u0, v0) = (" << k.u0 << ", " << k.v0
      << ") px\n  radial-tangential distortion k1 k2 p1 p2 = " << k.k1 << " " << k.k2 << " "
      << k.p1 << " " << k.p2 << "\n";
  return out.str();
}

}  // namespace camera_model
