// loadCameraFromYaml: builds the camera model named by `model_type` through ConfigFile.
#include <memory>

#include "camera_model/camera.h"
#include "camera_model/config_file.h"
#include "camera_model/pinhole_camera.h"

namespace camera_model {

CameraPtr loadCameraFromYaml(const std::string& path) {
  const ConfigFile config(path);
  // The camera block sits at the top level both in standalone camera files and in VINS configs.
  const ModelType type = modelTypeFromString(config.getString("model_type"), config.path());
  switch (type) {
    case ModelType::kPinhole:
      return std::make_shared<PinholeCamera>(PinholeParameters::fromConfig(config));
    case ModelType::kKannalaBrandt:
    case ModelType::kMei:
      break;
  }
  config.fail("model_type", "model " + modelTypeToString(type) + " is not available yet");
}

}  // namespace camera_model
