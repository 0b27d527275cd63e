#include "camera_model/kannala_brandt_camera.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "parameter_checks.h"

namespace camera_model {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kAngleTolerance = 1e-15;
constexpr int kMaxNewtonIterations = 50;
constexpr int kMaxBacktrackingHalvings = 30;
// Below this off-axis distance (relative to |P|) the projection uses its first-order expansion,
// which avoids 0/0 in the azimuth; the neglected terms are O(theta^2) relative, i.e. < 1e-24.
constexpr double kOnAxisRelativeRadius = 1e-12;
}  // namespace

KannalaBrandtParameters KannalaBrandtParameters::fromConfig(const ConfigFile& config) {
  const detail::CommonCameraKeys common = detail::readCommonCameraKeys(config);
  KannalaBrandtParameters params;
  params.camera_name = common.camera_name;
  params.image_width = common.image_width;
  params.image_height = common.image_height;
  params.k2 = config.getNestedDouble("projection_parameters", "k2");
  params.k3 = config.getNestedDouble("projection_parameters", "k3");
  params.k4 = config.getNestedDouble("projection_parameters", "k4");
  params.k5 = config.getNestedDouble("projection_parameters", "k5");
  params.mu = config.getNestedDouble("projection_parameters", "mu");
  params.mv = config.getNestedDouble("projection_parameters", "mv");
  params.u0 = config.getNestedDouble("projection_parameters", "u0");
  params.v0 = config.getNestedDouble("projection_parameters", "v0");
  params.validate(config.path());
  return params;
}

void KannalaBrandtParameters::validate(const std::string& source) const {
  detail::requireImageSize(source, image_width, image_height);
  detail::requireFinite(source, "projection_parameters.k2", k2);
  detail::requireFinite(source, "projection_parameters.k3", k3);
  detail::requireFinite(source, "projection_parameters.k4", k4);
  detail::requireFinite(source, "projection_parameters.k5", k5);
  detail::requirePositive(source, "projection_parameters.mu", mu);
  detail::requirePositive(source, "projection_parameters.mv", mv);
  detail::requireFinite(source, "projection_parameters.u0", u0);
  detail::requireFinite(source, "projection_parameters.v0", v0);
}

KannalaBrandtCamera::KannalaBrandtCamera(const KannalaBrandtParameters& parameters)
    : parameters_(parameters) {
  parameters_.validate("KannalaBrandtParameters");
}

double KannalaBrandtCamera::distortedRadius(double theta) const {
  const double t2 = theta * theta;
  const KannalaBrandtParameters& p = parameters_;
  return theta * (1.0 + t2 * (p.k2 + t2 * (p.k3 + t2 * (p.k4 + t2 * p.k5))));
}

double KannalaBrandtCamera::distortedRadiusDerivative(double theta) const {
  const double t2 = theta * theta;
  const KannalaBrandtParameters& p = parameters_;
  return 1.0 + t2 * (3.0 * p.k2 + t2 * (5.0 * p.k3 + t2 * (7.0 * p.k4 + t2 * 9.0 * p.k5)));
}

double KannalaBrandtCamera::incidenceAngle(double distorted_radius) const {
  if (!std::isfinite(distorted_radius)) return distorted_radius;
  double theta = std::clamp(distorted_radius, 0.0, kPi);  // the polynomial is ~ the identity
  double residual = distortedRadius(theta) - distorted_radius;
  for (int iteration = 0; iteration < kMaxNewtonIterations; ++iteration) {
    const double slope = distortedRadiusDerivative(theta);
    if (!(std::abs(slope) > 1e-300)) break;
    const double step = -residual / slope;
    // Backtrack until |residual| decreases, keeping theta in [0, pi].
    double scale = 1.0;
    bool improved = false;
    for (int halving = 0; halving < kMaxBacktrackingHalvings; ++halving) {
      const double candidate = std::clamp(theta + scale * step, 0.0, kPi);
      const double candidate_residual = distortedRadius(candidate) - distorted_radius;
      if (std::abs(candidate_residual) < std::abs(residual)) {
        theta = candidate;
        residual = candidate_residual;
        improved = true;
        break;
      }
      scale *= 0.5;
    }
    if (!improved || std::abs(scale * step) < kAngleTolerance) break;
  }
  return theta;
}

void KannalaBrandtCamera::liftSphere(const Eigen::Vector2d& p, Eigen::Vector3d& P) const {
  const double mx = (p.x() - parameters_.u0) / parameters_.mu;
  const double my = (p.y() - parameters_.v0) / parameters_.mv;
  const double radius = std::hypot(mx, my);
  const double theta = incidenceAngle(radius);
  const double phi = std::atan2(my, mx);
  const double sin_theta = std::sin(theta);
  P << sin_theta * std::cos(phi), sin_theta * std::sin(phi), std::cos(theta);
}

void KannalaBrandtCamera::liftProjective(const Eigen::Vector2d& p, Eigen::Vector3d& P) const {
  liftSphere(p, P);
  // Scale to z = 1 while that keeps the direction (well in front of the image plane).
  if (P.z() > 1e-12) P /= P.z();
}

void KannalaBrandtCamera::undistToPlane(const Eigen::Vector2d& p_u, Eigen::Vector2d& p) const {
  spaceToPlane(Eigen::Vector3d(p_u.x(), p_u.y(), 1.0), p);
}

void KannalaBrandtCamera::spaceToPlane(const Eigen::Vector3d& P, Eigen::Vector2d& p) const {
  const double off_axis = std::hypot(P.x(), P.y());
  const double theta = std::atan2(off_axis, P.z());
  const double theta_d = distortedRadius(theta);
  double cos_phi = 1.0;
  double sin_phi = 0.0;
  if (off_axis > 0.0) {
    cos_phi = P.x() / off_axis;
    sin_phi = P.y() / off_axis;
  }
  p << parameters_.mu * theta_d * cos_phi + parameters_.u0,
      parameters_.mv * theta_d * sin_phi + parameters_.v0;
}

void KannalaBrandtCamera::spaceToPlane(const Eigen::Vector3d& P, Eigen::Vector2d& p,
                                       Eigen::Matrix<double, 2, 3>& J) const {
  const double X = P.x();
  const double Y = P.y();
  const double Z = P.z();
  const double rho = std::hypot(X, Y);  // off-axis distance
  const double n2 = rho * rho + Z * Z;
  const double mu = parameters_.mu;
  const double mv = parameters_.mv;
  if (rho <= kOnAxisRelativeRadius * std::sqrt(n2) && Z > 0.0) {
    // On the axis theta ~ rho / Z and theta_d ~ theta: the pinhole limit.
    const double inv_z = 1.0 / Z;
    p << mu * X * inv_z + parameters_.u0, mv * Y * inv_z + parameters_.v0;
    J << mu * inv_z, 0.0, -mu * X * inv_z * inv_z,
         0.0, mv * inv_z, -mv * Y * inv_z * inv_z;
    return;
  }
  const double theta = std::atan2(rho, Z);
  const double r = distortedRadius(theta);
  const double dr = distortedRadiusDerivative(theta);
  const double c = X / rho;  // cos(phi)
  const double s = Y / rho;  // sin(phi)
  p << mu * r * c + parameters_.u0, mv * r * s + parameters_.v0;
  // theta = atan2(rho, Z): d(theta)/dX = Z c / n2, d(theta)/dY = Z s / n2, d(theta)/dZ = -rho / n2.
  // d(c)/dX = s^2 / rho, d(c)/dY = -c s / rho, d(s)/dX = -c s / rho, d(s)/dY = c^2 / rho.
  const double radial_term = dr * Z / n2;
  const double tangential_term = r / rho;
  J(0, 0) = mu * (radial_term * c * c + tangential_term * s * s);
  J(0, 1) = mu * (radial_term - tangential_term) * c * s;
  J(0, 2) = -mu * dr * rho * c / n2;
  J(1, 0) = mv * (radial_term - tangential_term) * c * s;
  J(1, 1) = mv * (radial_term * s * s + tangential_term * c * c);
  J(1, 2) = -mv * dr * rho * s / n2;
}

std::string KannalaBrandtCamera::parametersToString() const {
  std::ostringstream out;
  out.precision(10);
  const KannalaBrandtParameters& k = parameters_;
  out << "KANNALA_BRANDT camera '" << k.camera_name << "', " << k.image_width << "x"
      << k.image_height << " px\n  theta_d = theta (1 + k2 theta^2 + k3 theta^4 + k4 theta^6 + "
      << "k5 theta^8), k2..k5 = " << k.k2 << " " << k.k3 << " " << k.k4 << " " << k.k5
      << "\n  focal (mu, mv) = (" << k.mu << ", " << k.mv << ") px, centre (u0, v0) = (" << k.u0
      << ", " << k.v0 << ") px\n";
  return out.str();
}

}  // namespace camera_model
