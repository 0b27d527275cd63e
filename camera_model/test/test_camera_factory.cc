#include <gtest/gtest.h>

#include "camera_model/camera.h"
#include "camera_model/kannala_brandt_camera.h"
#include "camera_model/mei_camera.h"
#include "camera_model/pinhole_camera.h"
#include "camera_model/scaramuzza_camera.h"
#include "camera_test_utils.h"

namespace camera_model {
namespace {

using testing_utils::TempYamlFile;

// Expects `fn` to throw a ConfigError whose message names `key` and `path`; prints the message.
template <typename Fn>
void expectConfigErrorNaming(Fn fn, const std::string& key, const std::string& path) {
  try {
    fn();
    FAIL() << "expected ConfigError naming " << key;
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    std::printf("  error: %s\n", message.c_str());
    EXPECT_NE(message.find("'" + key + "'"), std::string::npos) << message;
    EXPECT_NE(message.find(path), std::string::npos) << message;
  }
}

const char* kPinholeBody =
    "model_type: PINHOLE\ncamera_name: cam\nimage_width: 640\nimage_height: 480\n"
    "distortion_parameters:\n   k1: -0.1\n   k2: 0.01\n   p1: 0.001\n   p2: -0.002\n"
    "projection_parameters:\n   fx: 400.0\n   fy: 401.0\n   cx: 320.0\n   cy: 240.0\n";

TEST(CameraFactory, LoadsEurocVinsConfigAsPinhole) {
  const CameraPtr camera = loadCameraFromYaml(testing_utils::eurocConfigPath());
  ASSERT_TRUE(camera);
  EXPECT_EQ(camera->modelType(), ModelType::kPinhole);
  EXPECT_EQ(camera->cameraName(), "camera");
  EXPECT_EQ(camera->imageWidth(), 752);
  EXPECT_EQ(camera->imageHeight(), 480);
  const auto* pinhole = dynamic_cast<const PinholeCamera*>(camera.get());
  ASSERT_NE(pinhole, nullptr);
  const PinholeParameters& p = pinhole->parameters();
  // EuRoC mav0/cam0/sensor.yaml values.
  EXPECT_DOUBLE_EQ(p.k1, -2.8340811e-01);
  EXPECT_DOUBLE_EQ(p.k2, 7.395907e-02);
  EXPECT_DOUBLE_EQ(p.p1, 1.9359e-04);
  EXPECT_DOUBLE_EQ(p.p2, 1.76187114e-05);
  EXPECT_DOUBLE_EQ(p.fx, 4.58654e+02);
  EXPECT_DOUBLE_EQ(p.fy, 4.57296e+02);
  EXPECT_DOUBLE_EQ(p.cx, 3.67215e+02);
  EXPECT_DOUBLE_EQ(p.cy, 2.48375e+02);
  std::printf("  figure: EuRoC fx loaded = %.3f (expected 458.654)\n", p.fx);
  std::printf("%s", camera->parametersToString().c_str());
}

TEST(CameraFactory, LoadsStandalonePinholeFile) {
  const TempYamlFile yaml("pinhole", kPinholeBody);
  const std::string& path = yaml.path();
  const CameraPtr camera = loadCameraFromYaml(path);
  EXPECT_EQ(camera->modelType(), ModelType::kPinhole);
  EXPECT_EQ(camera->cameraName(), "cam");
  EXPECT_EQ(camera->imageWidth(), 640);
  EXPECT_DOUBLE_EQ(dynamic_cast<const PinholeCamera&>(*camera).parameters().fy, 401.0);
}

TEST(CameraFactory, UnknownModelTypeNamesKeyAndFile) {
  const TempYamlFile yaml(
      "unknown_model", "model_type: OCAM_FOV\nimage_width: 10\nimage_height: 10\n");
  const std::string& path = yaml.path();
  expectConfigErrorNaming([&] { loadCameraFromYaml(path); }, "model_type", path);
}

TEST(CameraFactory, MissingModelTypeNamesKeyAndFile) {
  const TempYamlFile yaml("no_model", "image_width: 10\nimage_height: 10\n");
  const std::string& path = yaml.path();
  expectConfigErrorNaming([&] { loadCameraFromYaml(path); }, "model_type", path);
}

TEST(CameraFactory, MissingFocalLengthNamesKeyAndFile) {
  std::string body = kPinholeBody;
  body.replace(body.find("   fx: 400.0\n"), 13, "");
  const TempYamlFile yaml("no_fx", body);
  const std::string& path = yaml.path();
  expectConfigErrorNaming([&] { loadCameraFromYaml(path); }, "projection_parameters.fx", path);
}

TEST(CameraFactory, WrongTypeNamesKeyAndFile) {
  std::string body = kPinholeBody;
  body.replace(body.find("image_width: 640"), 16, "image_width: \"wide\"");
  const TempYamlFile yaml("bad_width", body);
  const std::string& path = yaml.path();
  expectConfigErrorNaming([&] { loadCameraFromYaml(path); }, "image_width", path);

  body = kPinholeBody;
  body.replace(body.find("k2: 0.01"), 8, "k2: \"small\"");
  const TempYamlFile yaml2("bad_k2", body);
  const std::string& path2 = yaml2.path();
  expectConfigErrorNaming([&] { loadCameraFromYaml(path2); }, "distortion_parameters.k2", path2);
}

TEST(CameraFactory, InvalidValuesNameKeyAndFile) {
  std::string body = kPinholeBody;
  body.replace(body.find("fy: 401.0"), 9, "fy: -401.0");
  const TempYamlFile yaml("negative_fy", body);
  const std::string& path = yaml.path();
  expectConfigErrorNaming([&] { loadCameraFromYaml(path); }, "projection_parameters.fy", path);

  body = kPinholeBody;
  body.replace(body.find("image_height: 480"), 17, "image_height: 0");
  const TempYamlFile yaml2("zero_height", body);
  const std::string& path2 = yaml2.path();
  expectConfigErrorNaming([&] { loadCameraFromYaml(path2); }, "image_height", path2);
}

TEST(CameraFactory, LoadsKannalaBrandtFile) {
  const CameraPtr camera =
      loadCameraFromYaml(testing_utils::testDataPath("kannala_brandt_512x512.yaml"));
  EXPECT_EQ(camera->modelType(), ModelType::kKannalaBrandt);
  EXPECT_EQ(camera->cameraName(), "fisheye_cam0");
  EXPECT_EQ(camera->imageWidth(), 512);
  const auto& p = dynamic_cast<const KannalaBrandtCamera&>(*camera).parameters();
  EXPECT_DOUBLE_EQ(p.k2, 3.4823894e-03);
  EXPECT_DOUBLE_EQ(p.k5, 2.0293674e-04);
  EXPECT_DOUBLE_EQ(p.mu, 1.9097848e+02);
  EXPECT_DOUBLE_EQ(p.v0, 2.5689744e+02);
  std::printf("%s", camera->parametersToString().c_str());
}

TEST(CameraFactory, LoadsMeiFile) {
  const CameraPtr camera = loadCameraFromYaml(testing_utils::testDataPath("mei_752x480.yaml"));
  EXPECT_EQ(camera->modelType(), ModelType::kMei);
  EXPECT_EQ(camera->imageHeight(), 480);
  const auto& p = dynamic_cast<const MeiCamera&>(*camera).parameters();
  EXPECT_DOUBLE_EQ(p.xi, 0.95);
  EXPECT_DOUBLE_EQ(p.k1, -0.25);
  EXPECT_DOUBLE_EQ(p.p2, -2.0e-4);
  EXPECT_DOUBLE_EQ(p.gamma2, 469.0);
  EXPECT_DOUBLE_EQ(p.u0, 367.0);
  std::printf("%s", camera->parametersToString().c_str());
}

TEST(CameraFactory, LoadsScaramuzzaFile) {
  // The original's layout: poly_parameters p0..p4, inv_poly_parameters p0..p19, affine_parameters.
  const CameraPtr camera =
      loadCameraFromYaml(testing_utils::testDataPath("scaramuzza_1280x960.yaml"));
  EXPECT_EQ(camera->modelType(), ModelType::kScaramuzza);
  EXPECT_EQ(camera->cameraName(), "omni_fisheye");
  EXPECT_EQ(camera->imageWidth(), 1280);
  EXPECT_EQ(camera->imageHeight(), 960);
  const auto& p = dynamic_cast<const ScaramuzzaCamera&>(*camera).parameters();
  EXPECT_DOUBLE_EQ(p.poly[0], -2.9029497e+02);
  EXPECT_DOUBLE_EQ(p.poly[4], 2.3313972e-09);
  ASSERT_EQ(p.inv_poly.size(), 20u);
  EXPECT_DOUBLE_EQ(p.inv_poly[1], 2.9145727158e+02);
  EXPECT_DOUBLE_EQ(p.inv_poly[19], 0.0);
  EXPECT_DOUBLE_EQ(p.ac, 1.0012);
  EXPECT_DOUBLE_EQ(p.ae, -4.5e-04);
  EXPECT_DOUBLE_EQ(p.cx, 641.2);
  EXPECT_DOUBLE_EQ(p.cy, 479.6);
  std::printf("%s", camera->parametersToString().c_str());
}

TEST(CameraFactory, LoadsScaramuzzaVinsConfig) {
  const CameraPtr camera =
      loadCameraFromYaml(std::string(VINS_REPO_DIR) + "/config/scaramuzza/scaramuzza_config.yaml");
  EXPECT_EQ(camera->modelType(), ModelType::kScaramuzza);
  EXPECT_EQ(dynamic_cast<const ScaramuzzaCamera&>(*camera).parameters().inv_poly.size(), 10u);
}

TEST(CameraFactory, MissingMirrorParameterNamesKeyAndFile) {
  const TempYamlFile yaml(
      "mei_no_xi",
      "model_type: MEI\nimage_width: 752\nimage_height: 480\nmirror_parameters:\n   chi: 1.0\n"
      "distortion_parameters:\n   k1: 0\n   k2: 0\n   p1: 0\n   p2: 0\n"
      "projection_parameters:\n   gamma1: 400\n   gamma2: 400\n   u0: 376\n   v0: 240\n");
  const std::string& path = yaml.path();
  expectConfigErrorNaming([&] { loadCameraFromYaml(path); }, "mirror_parameters.xi", path);
}

TEST(CameraFactory, KannalaBrandtBadFocalNamesKeyAndFile) {
  const TempYamlFile yaml(
      "kb_bad_mu",
      "model_type: KANNALA_BRANDT\nimage_width: 640\nimage_height: 480\n"
      "projection_parameters:\n   k2: 0\n   k3: 0\n   k4: 0\n   k5: 0\n   mu: -300\n"
      "   mv: 300\n   u0: 320\n   v0: 240\n");
  const std::string& path = yaml.path();
  expectConfigErrorNaming([&] { loadCameraFromYaml(path); }, "projection_parameters.mu", path);
}

TEST(CameraFactory, MissingFileIsConfigError) {
  EXPECT_THROW(loadCameraFromYaml("/nonexistent/camera.yaml"), ConfigError);
}

TEST(CameraFactory, ModelTypeStringsRoundTrip) {
  for (ModelType type : {ModelType::kPinhole, ModelType::kKannalaBrandt, ModelType::kMei,
                         ModelType::kScaramuzza}) {
    EXPECT_EQ(modelTypeFromString(modelTypeToString(type), "test"), type);
  }
  EXPECT_EQ(modelTypeFromString("kannala_brandt", "test"), ModelType::kKannalaBrandt);
  EXPECT_EQ(modelTypeFromString("scaramuzza", "test"), ModelType::kScaramuzza);  // camodocal's spelling
  expectConfigErrorNaming([] { modelTypeFromString("FOV", "some_file.yaml"); }, "model_type",
                          "some_file.yaml");
}

}  // namespace
}  // namespace camera_model
