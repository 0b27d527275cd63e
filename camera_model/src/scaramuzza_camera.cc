#include "camera_model/scaramuzza_camera.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

#include "parameter_checks.h"

namespace camera_model {

namespace {

constexpr double kHalfPi = 1.57079632679489661923;
// Below this off-axis distance (relative to |P|) the projection uses its first-order expansion,
// which avoids 0/0 in the azimuth.
constexpr double kOnAxisRelativeRadius = 1e-12;
// ac - ad ae at or below this is a singular (or mirroring) stretch.
constexpr double kMinAffineDeterminant = 1e-6;
// How far g(theta(rho)) may be from rho inside the image before the file is refused: the toolbox
// fits g to well below a pixel, so more means coefficients from another calibration or misordered.
constexpr double kMaxInverseMismatchPx = 1.0;
constexpr int kInverseCheckSamples = 64;
// Within this angle of the optical axis the fit's residual g(-pi/2) is faded out (see the header).
constexpr double kAxisFadeAngle = 1.0 * kHalfPi / 90.0;

// c[0] + c[1] x + ... + c[n-1] x^(n-1), by Horner's rule.
double polynomial(const double* c, int n, double x) {
  double value = 0.0;
  for (int i = n - 1; i >= 0; --i) value = value * x + c[i];
  return value;
}

double polynomialDerivative(const double* c, int n, double x) {
  double value = 0.0;
  for (int i = n - 1; i >= 1; --i) value = value * x + i * c[i];
  return value;
}

// "p<k>" with 0 <= k < limit -> k; anything else -> -1.
int coefficientIndex(const std::string& key, int limit) {
  if (key.size() < 2 || key[0] != 'p') return -1;
  const std::string digits = key.substr(1);
  if (!std::all_of(digits.begin(), digits.end(),
                   [](unsigned char ch) { return std::isdigit(ch) != 0; }) ||
      digits.size() > 3) {
    return -1;
  }
  const int index = std::stoi(digits);
  if (std::to_string(index) != digits || index >= limit) return -1;  // no "p01"
  return index;
}

// Number of coefficients in the map `map_key` (p0..p(n-1), no gaps, n <= limit); unknown keys and
// gaps are errors naming the key.
int readCoefficientCount(const ConfigFile& config, const std::string& map_key, int limit) {
  int count = 0;
  const std::vector<std::string> keys = config.nestedKeys(map_key);
  for (const std::string& key : keys) {
    const int index = coefficientIndex(key, limit);
    if (index < 0) {
      config.fail(map_key + "." + key,
                  "unexpected key (expected p0..p" + std::to_string(limit - 1) + ")");
    }
    count = std::max(count, index + 1);
  }
  for (int i = 0; i < count; ++i) {
    const std::string key = "p" + std::to_string(i);
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
      config.fail(map_key + "." + key, "missing: the coefficients must run p0, p1, ... without gaps");
    }
  }
  return count;
}

}  // namespace

ScaramuzzaParameters ScaramuzzaParameters::fromConfig(const ConfigFile& config) {
  const detail::CommonCameraKeys common = detail::readCommonCameraKeys(config);
  ScaramuzzaParameters params;
  params.camera_name = common.camera_name;
  params.image_width = common.image_width;
  params.image_height = common.image_height;
  readCoefficientCount(config, "poly_parameters", kPolySize);  // rejects unknown keys
  for (int i = 0; i < kPolySize; ++i) {
    params.poly[i] = config.getNestedDouble("poly_parameters", "p" + std::to_string(i));
  }
  const int inverse_count =
      readCoefficientCount(config, "inv_poly_parameters", kMaxInversePolySize);
  params.inv_poly.resize(inverse_count);
  for (int i = 0; i < inverse_count; ++i) {
    params.inv_poly[i] = config.getNestedDouble("inv_poly_parameters", "p" + std::to_string(i));
  }
  params.ac = config.getNestedDouble("affine_parameters", "ac");
  params.ad = config.getNestedDouble("affine_parameters", "ad");
  params.ae = config.getNestedDouble("affine_parameters", "ae");
  params.cx = config.getNestedDouble("affine_parameters", "cx");
  params.cy = config.getNestedDouble("affine_parameters", "cy");
  params.validate(config.path());
  return params;
}

void ScaramuzzaParameters::validate(const std::string& source) const {
  detail::requireImageSize(source, image_width, image_height);
  for (int i = 0; i < kPolySize; ++i) {
    detail::requireFinite(source, "poly_parameters.p" + std::to_string(i), poly[i]);
  }
  if (!(poly[0] < 0.0)) {
    std::ostringstream msg;
    msg << "must be < 0 (OCamCalib's a0: the optical axis is -z of the toolbox's frame; 0 leaves "
           "the centre pixel without a ray), got " << poly[0];
    detail::failParameter(source, "poly_parameters.p0", msg.str());
  }
  const int inverse_count = static_cast<int>(inv_poly.size());
  if (inverse_count < 1 || inverse_count > kMaxInversePolySize) {
    detail::failParameter(source, "inv_poly_parameters",
                          "needs 1 to 20 coefficients p0.., got " + std::to_string(inverse_count));
  }
  for (int i = 0; i < inverse_count; ++i) {
    detail::requireFinite(source, "inv_poly_parameters.p" + std::to_string(i), inv_poly[i]);
  }
  if (std::all_of(inv_poly.begin(), inv_poly.end(), [](double c) { return c == 0.0; })) {
    detail::failParameter(source, "inv_poly_parameters",
                          "all coefficients are 0 (every point would project to the centre)");
  }
  detail::requireFinite(source, "affine_parameters.ac", ac);
  detail::requireFinite(source, "affine_parameters.ad", ad);
  detail::requireFinite(source, "affine_parameters.ae", ae);
  detail::requireFinite(source, "affine_parameters.cx", cx);
  detail::requireFinite(source, "affine_parameters.cy", cy);
  const double determinant = ac - ad * ae;
  if (!(determinant > kMinAffineDeterminant)) {
    std::ostringstream msg;
    msg << "the stretch matrix [ac ad; ae 1] is singular or mirrors the image (ac - ad * ae = "
        << determinant << ", must be > " << kMinAffineDeterminant << ")";
    detail::failParameter(source, "affine_parameters.ac", msg.str());
  }
  // g must invert f where the image has pixels: over the largest disc about the centre that fits
  // in the image (a lens' image circle may be smaller than the corners' radius).
  const double inscribed_radius =
      std::max(0.0, std::min({cx, cy, image_width - 1.0 - cx, image_height - 1.0 - cy}));
  for (int k = 0; k <= kInverseCheckSamples; ++k) {
    const double rho = inscribed_radius * k / kInverseCheckSamples;
    const double theta = std::atan2(polynomial(poly.data(), kPolySize, rho), rho);
    const double back = polynomial(inv_poly.data(), inverse_count, theta);
    if (!(std::abs(back - rho) <= kMaxInverseMismatchPx)) {
      std::ostringstream msg;
      msg << "does not invert poly_parameters: the ray lifted from rho = " << rho
          << " px projects back to rho = " << back << " px (more than " << kMaxInverseMismatchPx
          << " px off inside the image)";
      detail::failParameter(source, "inv_poly_parameters", msg.str());
    }
  }
}

ScaramuzzaCamera::ScaramuzzaCamera(const ScaramuzzaParameters& parameters)
    : parameters_(parameters) {
  parameters_.validate("ScaramuzzaParameters");
  // The original's files pad the inverse polynomial to 20 coefficients with zeros: skip those.
  inverse_size_ = static_cast<int>(parameters_.inv_poly.size());
  while (parameters_.inv_poly[inverse_size_ - 1] == 0.0) --inverse_size_;  // not all zero
}

double ScaramuzzaCamera::forwardPolynomial(double rho) const {
  return polynomial(parameters_.poly.data(), ScaramuzzaParameters::kPolySize, rho);
}

double ScaramuzzaCamera::inversePolynomial(double theta) const {
  return polynomial(parameters_.inv_poly.data(), inverse_size_, theta);
}

double ScaramuzzaCamera::sensorRadius(double theta, double& derivative) const {
  const double* g = parameters_.inv_poly.data();
  const int g_size = inverse_size_;
  double rho = polynomial(g, g_size, theta);
  derivative = polynomialDerivative(g, g_size, theta);
  const double angle_from_axis = theta + kHalfPi;
  if (angle_from_axis < kAxisFadeAngle) {
    // rho -= g(-pi/2) (1 - angle / fade)^2: 0 on the axis, the toolbox's g from the fade angle on.
    const double residual_on_axis = polynomial(g, g_size, -kHalfPi);
    const double remaining = 1.0 - angle_from_axis / kAxisFadeAngle;
    rho -= residual_on_axis * remaining * remaining;
    derivative += 2.0 * residual_on_axis * remaining / kAxisFadeAngle;
  }
  return rho;
}

void ScaramuzzaCamera::liftSphere(const Eigen::Vector2d& p, Eigen::Vector3d& P) const {
  const ScaramuzzaParameters& k = parameters_;
  const double du = p.x() - k.cx;
  const double dv = p.y() - k.cy;
  // [ac ad; ae 1]^-1 = [1 -ad; -ae ac] / (ac - ad ae).
  const double inv_determinant = 1.0 / (k.ac - k.ad * k.ae);
  const double x = (du - k.ad * dv) * inv_determinant;
  const double y = (k.ac * dv - k.ae * du) * inv_determinant;
  P << x, y, -forwardPolynomial(std::hypot(x, y));
  P.normalize();  // p0 < 0: never the zero vector
}

void ScaramuzzaCamera::liftProjective(const Eigen::Vector2d& p, Eigen::Vector3d& P) const {
  liftSphere(p, P);
  // Scale to z = 1 while that keeps the direction (well in front of the image plane).
  if (P.z() > 1e-12) P /= P.z();
}

void ScaramuzzaCamera::undistToPlane(const Eigen::Vector2d& p_u, Eigen::Vector2d& p) const {
  spaceToPlane(Eigen::Vector3d(p_u.x(), p_u.y(), 1.0), p);
}

void ScaramuzzaCamera::spaceToPlane(const Eigen::Vector3d& P, Eigen::Vector2d& p) const {
  Eigen::Matrix<double, 2, 3> unused_jacobian;
  spaceToPlane(P, p, unused_jacobian);
}

void ScaramuzzaCamera::spaceToPlane(const Eigen::Vector3d& P, Eigen::Vector2d& p,
                                    Eigen::Matrix<double, 2, 3>& J) const {
  const ScaramuzzaParameters& k = parameters_;
  const double X = P.x();
  const double Y = P.y();
  const double Z = P.z();
  const double off_axis = std::hypot(X, Y);
  const double n2 = off_axis * off_axis + Z * Z;
  // q: the sensor-plane point (before the stretch) and dq/dP.
  Eigen::Vector2d q;
  Eigen::Matrix<double, 2, 3> dq;
  if (off_axis <= kOnAxisRelativeRadius * std::sqrt(n2)) {
    if (Z > 0.0) {
      // theta ~ -pi/2 + off_axis / Z and rho(-pi/2) = 0, so q ~ rho'(-pi/2) (X, Y) / Z: a pinhole.
      double focal = 0.0;
      sensorRadius(-kHalfPi, focal);
      const double inv_z = 1.0 / Z;
      q << focal * X * inv_z, focal * Y * inv_z;
      dq << focal * inv_z, 0.0, -focal * X * inv_z * inv_z,
            0.0, focal * inv_z, -focal * Y * inv_z * inv_z;
    } else {
      // Straight backwards (or P = 0): no azimuth, and outside any lens' field of view.
      q << inversePolynomial(kHalfPi), 0.0;
      dq.setZero();
    }
  } else {
    const double theta = std::atan2(-Z, off_axis);
    double drho = 0.0;
    const double rho = sensorRadius(theta, drho);
    const double c = X / off_axis;  // cos(azimuth)
    const double s = Y / off_axis;  // sin(azimuth)
    q << rho * c, rho * s;
    // d(theta)/dP = (Z X / off_axis, Z Y / off_axis, -off_axis) / n2;
    // d(c)/dX = s^2 / off_axis, d(c)/dY = d(s)/dX = -c s / off_axis, d(s)/dY = c^2 / off_axis.
    const double radial = drho * Z / n2;
    const double tangential = rho / off_axis;
    dq(0, 0) = radial * c * c + tangential * s * s;
    dq(0, 1) = (radial - tangential) * c * s;
    dq(0, 2) = -drho * off_axis * c / n2;
    dq(1, 0) = dq(0, 1);
    dq(1, 1) = radial * s * s + tangential * c * c;
    dq(1, 2) = -drho * off_axis * s / n2;
  }
  p << k.ac * q.x() + k.ad * q.y() + k.cx, k.ae * q.x() + q.y() + k.cy;
  J.row(0) = k.ac * dq.row(0) + k.ad * dq.row(1);
  J.row(1) = k.ae * dq.row(0) + dq.row(1);
}

std::string ScaramuzzaCamera::parametersToString() const {
  const ScaramuzzaParameters& k = parameters_;
  std::ostringstream out;
  out.precision(10);
  out << "SCARAMUZZA camera '" << k.camera_name << "', " << k.image_width << "x"
      << k.image_height << " px\n"
      << "  forward  f(rho)   = sum p_i rho^i, p0..p4:";
  for (double c : k.poly) out << " " << c;
  out << "\n  inverse  g(theta) = sum p_i theta^i, p0..p" << k.inv_poly.size() - 1 << ":";
  for (double c : k.inv_poly) out << " " << c;
  out << "\n  stretch  [ac ad; ae 1] = [" << k.ac << " " << k.ad << "; " << k.ae << " 1]"
      << ", centre (cx, cy) = (" << k.cx << ", " << k.cy << ") px\n";
  return out.str();
}

}  // namespace camera_model
