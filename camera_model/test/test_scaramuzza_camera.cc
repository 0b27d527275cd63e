// SCARAMUZZA (OCamCalib) model against independent references: pixel/ray values computed in
// Python (numpy, bisection to machine precision) and a bisection root-finding of the forward
// polynomial written here; plus loading and every kind of bad parameter.
#include "camera_model/scaramuzza_camera.h"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <random>
#include <regex>
#include <sstream>

#include "camera_test_utils.h"

namespace camera_model {
namespace {

using testing_utils::TempYamlFile;

constexpr double kDeg = M_PI / 180.0;
// The test lens' inverse polynomial was fit to 0.001 px; rounding and the stretch add less.
constexpr double kProjectionTolerancePx = 0.01;

const std::string kCameraFile = "scaramuzza_1280x960.yaml";

ScaramuzzaCamera loadCamera() {
  return ScaramuzzaCamera(
      ScaramuzzaParameters::fromConfig(ConfigFile(testing_utils::testDataPath(kCameraFile))));
}

// The forward model written out independently of the class: pixel -> unit ray.
Eigen::Vector3d referenceLift(const ScaramuzzaParameters& k, const Eigen::Vector2d& pixel) {
  Eigen::Matrix2d stretch;
  stretch << k.ac, k.ad, k.ae, 1.0;
  const Eigen::Vector2d xy = stretch.inverse() * (pixel - Eigen::Vector2d(k.cx, k.cy));
  const double rho = xy.norm();
  double f = 0.0;
  for (int i = 0; i < 5; ++i) f += k.poly[i] * std::pow(rho, i);
  return Eigen::Vector3d(xy.x(), xy.y(), -f).normalized();
}

// Exact projection through the forward polynomial: bisection for the sensor radius whose ray
// makes the point's angle with the optical axis (the angle grows with rho on [0, max_rho]).
Eigen::Vector2d referenceProject(const ScaramuzzaParameters& k, const Eigen::Vector3d& P,
                                 double max_rho = 600.0) {
  const double off_axis = std::hypot(P.x(), P.y());
  const double angle = std::atan2(off_axis, P.z());
  const auto rayAngle = [&](double rho) {
    double f = 0.0;
    for (int i = 0; i < 5; ++i) f += k.poly[i] * std::pow(rho, i);
    return std::atan2(rho, -f);
  };
  double low = 0.0;
  double high = max_rho;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (low + high);
    (rayAngle(mid) < angle ? low : high) = mid;
  }
  const Eigen::Vector2d q = low * Eigen::Vector2d(P.x(), P.y()) / off_axis;
  return Eigen::Vector2d(k.ac * q.x() + k.ad * q.y() + k.cx, k.ae * q.x() + q.y() + k.cy);
}

Eigen::Vector3d randomRay(std::mt19937& rng, double max_angle) {
  std::uniform_real_distribution<double> angle(0.0, max_angle);
  std::uniform_real_distribution<double> azimuth(-M_PI, M_PI);
  std::uniform_real_distribution<double> distance(0.5, 20.0);
  const double theta = angle(rng);
  const double phi = azimuth(rng);
  const double d = distance(rng);
  return Eigen::Vector3d(d * std::sin(theta) * std::cos(phi), d * std::sin(theta) * std::sin(phi),
                         d * std::cos(theta));
}

double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

TEST(ScaramuzzaCamera, ForwardModelIsMonotonicOverTheLens) {
  // Precondition of the bisection reference: the ray angle grows with rho up to 600 px.
  const ScaramuzzaParameters k = loadCamera().parameters();
  double previous = -1.0;
  int decreasing = 0;
  for (double pixel_x = k.cx; pixel_x < k.cx + 600.0; pixel_x += 1.0) {
    const Eigen::Vector3d ray = referenceLift(k, Eigen::Vector2d(pixel_x, k.cy));
    const double angle = std::acos(std::clamp(ray.z(), -1.0, 1.0));
    if (angle <= previous) ++decreasing;
    previous = angle;
  }
  std::printf("  figure: SCARAMUZZA non-increasing ray-angle steps over rho 0..600 px = %d "
              "(threshold 0), widest ray %.1f deg\n", decreasing, previous / kDeg);
  EXPECT_EQ(decreasing, 0);
  EXPECT_GT(previous / kDeg, 95.0);  // a > 190 deg lens
}

TEST(ScaramuzzaCamera, LiftMatchesPythonReference) {
  // numpy: (x, y) = solve([[ac, ad], [ae, 1]], (u - cx, v - cy)), ray = (x, y, -f(|(x, y)|)).
  const ScaramuzzaCamera camera = loadCamera();
  const struct {
    Eigen::Vector2d pixel;
    Eigen::Vector3d ray;
  } cases[] = {
      {{900.0, 300.0}, {0.726391976841, -0.504163936337, 0.467090378061}},
      {{1100.0, 700.0}, {0.886450715829, 0.426869337555, -0.178851047136}},  // 100 deg off axis
  };
  double worst = 0.0;
  for (const auto& c : cases) {
    Eigen::Vector3d sphere;
    camera.liftSphere(c.pixel, sphere);
    worst = std::max(worst, (sphere - c.ray).norm());
  }
  std::printf("  figure: SCARAMUZZA liftSphere vs numpy reference max diff = %.2e "
              "(threshold 1e-10)\n", worst);
  EXPECT_LT(worst, 1e-10);
}

TEST(ScaramuzzaCamera, ProjectionMatchesPythonRootFinding) {
  // numpy: bisection of atan2(rho, -f(rho)) = angle of P, then the stretch and the centre.
  const ScaramuzzaCamera camera = loadCamera();
  const struct {
    Eigen::Vector3d point;
    Eigen::Vector2d pixel;
  } cases[] = {
      {{1.0, -0.5, 0.3}, {980.947569040, 309.726215480}},   // 75 deg off axis
      {{-0.2, 0.9, -0.1}, {535.702098093, 955.101284563}},  // 96 deg: behind the image plane
  };
  double worst = 0.0;
  for (const auto& c : cases) {
    Eigen::Vector2d pixel;
    camera.spaceToPlane(c.point, pixel);
    worst = std::max(worst, (pixel - c.pixel).norm());
  }
  std::printf("  figure: SCARAMUZZA spaceToPlane vs numpy root-finding max error = %.2e px "
              "(threshold %.2f px)\n", worst, kProjectionTolerancePx);
  EXPECT_LT(worst, kProjectionTolerancePx);
}

TEST(ScaramuzzaCamera, ProjectionMatchesForwardRootFindingOverTheField) {
  // The inverse polynomial is a fit of the exact forward model: its error over 0..95 deg.
  const ScaramuzzaCamera camera = loadCamera();
  std::mt19937 rng(7);
  double worst_pixel = 0.0;
  double worst_direction = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d P = randomRay(rng, 95.0 * kDeg);
    Eigen::Vector2d pixel;
    camera.spaceToPlane(P, pixel);
    worst_pixel = std::max(worst_pixel, (pixel - referenceProject(camera.parameters(), P)).norm());
    Eigen::Vector3d lifted;
    camera.liftSphere(pixel, lifted);
    worst_direction = std::max(worst_direction, angleBetween(lifted, P));
  }
  std::printf("  figure: SCARAMUZZA spaceToPlane vs bisection of the forward polynomial, 2000 "
              "rays 0-95 deg: max error = %.2e px (threshold %.2f px)\n", worst_pixel,
              kProjectionTolerancePx);
  std::printf("  figure: SCARAMUZZA liftSphere(spaceToPlane(P)) vs P max angle = %.2e rad "
              "(threshold 5e-5 rad ~ 0.015 px at 290 px/rad)\n", worst_direction);
  EXPECT_LT(worst_pixel, kProjectionTolerancePx);
  EXPECT_LT(worst_direction, 5e-5);
}

TEST(ScaramuzzaCamera, RoundTripInsideImageCircle) {
  const ScaramuzzaCamera camera = loadCamera();
  const ScaramuzzaParameters& k = camera.parameters();
  std::vector<Eigen::Vector2d> grid;
  for (const Eigen::Vector2d& pixel : testing_utils::imageGrid(camera, 8.0)) {
    if ((pixel - Eigen::Vector2d(k.cx, k.cy)).norm() < 480.0) grid.push_back(pixel);
  }
  const auto result = testing_utils::roundTrip(camera, grid);
  double worst_reference = 0.0;
  for (const Eigen::Vector2d& pixel : grid) {
    Eigen::Vector3d sphere;
    camera.liftSphere(pixel, sphere);
    worst_reference = std::max(worst_reference, angleBetween(sphere, referenceLift(k, pixel)));
  }
  std::printf("  figure: SCARAMUZZA round trip over %d px of the image circle = %.2e px "
              "(threshold %.2f px)\n", result.points, result.max_pixel_error,
              kProjectionTolerancePx);
  std::printf("  figure: SCARAMUZZA liftSphere vs forward formula max angle = %.2e rad, "
              "| |liftSphere| - 1 | = %.2e, sphere vs projective ray = %.2e rad "
              "(thresholds 1e-12)\n", worst_reference, result.max_sphere_norm_error,
              result.max_ray_angle);
  EXPECT_GT(result.points, 10000);
  EXPECT_LT(result.max_pixel_error, kProjectionTolerancePx);
  EXPECT_LT(worst_reference, 1e-12);
  EXPECT_LT(result.max_sphere_norm_error, 1e-12);
  EXPECT_LT(result.max_ray_angle, 1e-12);
}

TEST(ScaramuzzaCamera, LiftProjectiveIsUnitDepthInFront) {
  const ScaramuzzaCamera camera = loadCamera();
  Eigen::Vector3d ray;
  camera.liftProjective(Eigen::Vector2d(900.0, 300.0), ray);
  EXPECT_NEAR(ray.z(), 1.0, 1e-15);
  camera.liftProjective(Eigen::Vector2d(1100.0, 700.0), ray);  // 100 deg: the sphere point
  EXPECT_NEAR(ray.norm(), 1.0, 1e-12);
  EXPECT_LT(ray.z(), 0.0);
  camera.liftProjective(Eigen::Vector2d(camera.parameters().cx, camera.parameters().cy), ray);
  std::printf("  figure: SCARAMUZZA centre pixel ray = (%.1e, %.1e, %.3f) (expected (0, 0, 1))\n",
              ray.x(), ray.y(), ray.z());
  EXPECT_LT((ray - Eigen::Vector3d(0.0, 0.0, 1.0)).norm(), 1e-15);
}

TEST(ScaramuzzaCamera, AnalyticJacobianMatchesNumeric) {
  const ScaramuzzaCamera camera = loadCamera();
  std::mt19937 rng(11);
  const double worst = testing_utils::maxJacobianRelativeError(
      camera, 500, [&] { return randomRay(rng, 95.0 * kDeg); });
  // On and next to the optical axis (the first-order branch and just outside it).
  std::vector<Eigen::Vector3d> axial = {{0.0, 0.0, 2.0}, {1e-13, -2e-13, 1.0}, {1e-9, 0.0, 3.0}};
  size_t next = 0;
  const double worst_axial = testing_utils::maxJacobianRelativeError(
      camera, static_cast<int>(axial.size()), [&] { return axial[next++]; });
  std::printf("  figure: SCARAMUZZA spaceToPlane Jacobian max rel. error (analytic vs central "
              "differences): 500 rays 0-95 deg = %.2e, on the axis = %.2e (threshold 1e-6)\n",
              worst, worst_axial);
  EXPECT_LT(worst, 1e-6);
  EXPECT_LT(worst_axial, 1e-6);
}

TEST(ScaramuzzaCamera, ProjectionIsContinuousAcrossTheAxis) {
  // The toolbox's g(-pi/2) != 0 would put rays just either side of the axis 2 g(-pi/2) apart;
  // the gap must instead shrink with the offset, at the lens' ~290 px/rad near the axis.
  const ScaramuzzaCamera camera = loadCamera();
  const Eigen::Vector2d centre(camera.parameters().cx, camera.parameters().cy);
  double lowest_rate = 1e300;
  double highest_rate = 0.0;
  for (double off_axis : {1e-9, 1e-7, 1e-5, 1e-3}) {
    Eigen::Vector2d left;
    Eigen::Vector2d right;
    camera.spaceToPlane(Eigen::Vector3d(-off_axis, 0.0, 1.0), left);
    camera.spaceToPlane(Eigen::Vector3d(off_axis, 0.0, 1.0), right);
    const double rate = (right - left).norm() / (2.0 * off_axis);
    lowest_rate = std::min(lowest_rate, rate);
    highest_rate = std::max(highest_rate, rate);
  }
  Eigen::Vector2d on_axis;
  camera.spaceToPlane(Eigen::Vector3d(0.0, 0.0, 1.0), on_axis);
  std::printf("  figure: SCARAMUZZA gap across the axis / (2 offset), offsets 1e-9..1e-3 rad: "
              "%.2f..%.2f px/rad (expected 280..300); axis -> centre %.1e px (g(-pi/2) = "
              "%.1e px)\n", lowest_rate, highest_rate, (on_axis - centre).norm(),
              camera.inversePolynomial(-M_PI / 2.0));
  EXPECT_GT(lowest_rate, 280.0);
  EXPECT_LT(highest_rate, 300.0);
  EXPECT_LT((on_axis - centre).norm(), 1e-12);
}

TEST(ScaramuzzaCamera, UndistToPlaneMatchesSpaceToPlane) {
  const ScaramuzzaCamera camera = loadCamera();
  Eigen::Vector2d from_normalized;
  Eigen::Vector2d from_space;
  camera.undistToPlane(Eigen::Vector2d(0.4, -0.3), from_normalized);
  camera.spaceToPlane(Eigen::Vector3d(0.8, -0.6, 2.0), from_space);
  const double diff = (from_normalized - from_space).norm();
  std::printf("  figure: SCARAMUZZA undistToPlane vs spaceToPlane diff = %.2e px "
              "(threshold 1e-12)\n", diff);
  EXPECT_LT(diff, 1e-12);
}

TEST(ScaramuzzaCamera, ToolboxLengthInverseListEqualsPaddedList) {
  // The shipped VINS config lists the 10 coefficients the toolbox fit; the test file pads them to
  // the original's 20 with zeros: both must be the same camera.
  const ScaramuzzaCamera padded = loadCamera();
  const ScaramuzzaCamera toolbox(ScaramuzzaParameters::fromConfig(
      ConfigFile(std::string(VINS_REPO_DIR) + "/config/scaramuzza/scaramuzza_config.yaml")));
  EXPECT_EQ(padded.parameters().inv_poly.size(), 20u);
  EXPECT_EQ(toolbox.parameters().inv_poly.size(), 10u);
  std::mt19937 rng(3);
  double worst = 0.0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d P = randomRay(rng, 95.0 * kDeg);
    Eigen::Vector2d a;
    Eigen::Vector2d b;
    padded.spaceToPlane(P, a);
    toolbox.spaceToPlane(P, b);
    worst = std::max(worst, (a - b).norm());
  }
  std::printf("  figure: SCARAMUZZA 10 vs 20 (zero-padded) inverse coefficients max pixel diff = "
              "%.2e (threshold 1e-9)\n", worst);
  EXPECT_LT(worst, 1e-9);
}

// --- bad parameters: one test per kind, each error names the key (and the file when read) ---

void expectErrorNaming(const std::function<void()>& fn, const std::string& key,
                       const std::string& source) {
  try {
    fn();
    ADD_FAILURE() << "expected a ConfigError naming " << key;
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    std::printf("  error: %s\n", message.c_str());
    EXPECT_NE(message.find("'" + key + "'"), std::string::npos) << message;
    EXPECT_NE(message.find(source), std::string::npos) << message;
  }
}

void expectParametersRejected(const ScaramuzzaParameters& params, const std::string& key) {
  expectErrorNaming([&] { ScaramuzzaCamera camera(params); }, key, "ScaramuzzaParameters");
}

// The test camera file with `pattern` replaced, as a temporary file (the path is in the error).
std::string cameraFileText(const std::string& pattern, const std::string& replacement) {
  std::ifstream in(testing_utils::testDataPath(kCameraFile));
  std::stringstream text;
  text << in.rdbuf();
  std::string body = text.str();
  body = body.substr(body.find('\n') + 1);  // TempYamlFile writes the %YAML line
  const std::regex regex(pattern);
  EXPECT_TRUE(std::regex_search(body, regex)) << pattern;
  return std::regex_replace(body, regex, replacement, std::regex_constants::format_first_only);
}

void expectFileRejected(const std::string& name, const std::string& pattern,
                        const std::string& replacement, const std::string& key) {
  const TempYamlFile yaml(name, cameraFileText(pattern, replacement));
  const std::string& path = yaml.path();
  expectErrorNaming([&] { loadCameraFromYaml(path); }, key, path);
}

TEST(ScaramuzzaParameters, NonFiniteValueNamesKey) {
  ScaramuzzaParameters params = loadCamera().parameters();
  params.poly[3] = std::nan("");
  expectParametersRejected(params, "poly_parameters.p3");
  params = loadCamera().parameters();
  params.inv_poly[4] = INFINITY;
  expectParametersRejected(params, "inv_poly_parameters.p4");
  params = loadCamera().parameters();
  params.cy = std::nan("");
  expectParametersRejected(params, "affine_parameters.cy");
  expectFileRejected("nan_ad", "ad: [^\n]*", "ad: .nan", "affine_parameters.ad");
}

TEST(ScaramuzzaParameters, ZeroPolynomialNamesKey) {
  ScaramuzzaParameters params = loadCamera().parameters();
  params.poly.fill(0.0);
  expectParametersRejected(params, "poly_parameters.p0");
  params = loadCamera().parameters();
  params.poly[0] = 290.0;  // the wrong sign: the lens would look backwards
  expectParametersRejected(params, "poly_parameters.p0");
  params = loadCamera().parameters();
  std::fill(params.inv_poly.begin(), params.inv_poly.end(), 0.0);
  expectParametersRejected(params, "inv_poly_parameters");
}

TEST(ScaramuzzaParameters, SingularAffineNamesKey) {
  ScaramuzzaParameters params = loadCamera().parameters();
  params.ad = 2.0;
  params.ae = 0.5 * params.ac;  // ac - ad ae = 0
  expectParametersRejected(params, "affine_parameters.ac");
  expectFileRejected("mirror_ac", "ac: [^\n]*", "ac: -1.0", "affine_parameters.ac");
}

TEST(ScaramuzzaParameters, BadImageSizeNamesKey) {
  ScaramuzzaParameters params = loadCamera().parameters();
  params.image_height = 0;
  expectParametersRejected(params, "image_height");
  expectFileRejected("zero_width", "image_width: 1280", "image_width: -1280", "image_width");
}

TEST(ScaramuzzaParameters, BadCoefficientListNamesKey) {
  ScaramuzzaParameters params = loadCamera().parameters();
  params.inv_poly.clear();
  expectParametersRejected(params, "inv_poly_parameters");
  params.inv_poly.assign(21, 1.0);
  expectParametersRejected(params, "inv_poly_parameters");
  // More than 20, a gap, a stray key, a missing forward coefficient.
  expectFileRejected("inv_p20", "   p19: 0.0\n", "   p19: 0.0\n   p20: 0.0\n",
                     "inv_poly_parameters.p20");
  expectFileRejected("inv_gap", "   p2: 1.5576103063e\\+01\n", "", "inv_poly_parameters.p2");
  expectFileRejected("poly_stray", "   p4: 2.3313972e-09\n", "   p4: 2.3313972e-09\n   k1: 0\n",
                     "poly_parameters.k1");
  expectFileRejected("poly_missing", "   p2: 1.2528045e-03\n", "", "poly_parameters.p2");
  expectFileRejected("no_cy", "   cy: 479.6\n", "", "affine_parameters.cy");
}

TEST(ScaramuzzaParameters, InverseFromAnotherLensNamesKey) {
  // An inverse polynomial 2% off (another lens, or a wrong unit) is refused, not used silently.
  ScaramuzzaParameters params = loadCamera().parameters();
  for (double& c : params.inv_poly) c *= 1.02;
  expectParametersRejected(params, "inv_poly_parameters");
  // Coefficients in the reverse order (as some tools print polynomials).
  params = loadCamera().parameters();
  std::reverse(params.inv_poly.begin(), params.inv_poly.begin() + 10);
  expectParametersRejected(params, "inv_poly_parameters");
}

}  // namespace
}  // namespace camera_model
