// loadCameraFromYaml: builds the camera model named by `model_type` through ConfigFile.
#include <memory>

#include "camera_model/camera.h"
#include "camera_model/config_file.h"
#include "camera_model/kannala_brandt_camera.h"
#include "camera_model/mei_camera.h"
#include "camera_model/pinhole_camera.h"
#include "camera_model/scaramuzza_camera.h"

namespace camera_model {

CameraPtr loadCameraFromYaml(const std::string& path) {
  const ConfigFile config(path);
  // The camera block sits at the top level both in standalone camera files and in VINS configs.
  const ModelType type = modelTypeFromString(config.getString("model_type"), config.path());
  switch (type) {
    case ModelType::kPinhole:
      return std::make_shared<PinholeCamera>(PinholeParameters::fromConfig(config));
    case ModelType::kKannalaBrandt:
      return std::make_shared<KannalaBrandtCamera>(KannalaBrandtParameters::fromConfig(config));
    case ModelType::kMei:
      return std::make_shared<MeiCamera>(MeiParameters::fromConfig(config));
    case ModelType::kScaramuzza:
      return std::make_shared<ScaramuzzaCamera>(ScaramuzzaParameters::fromConfig(config));
  }
  config.fail("model_type", "unhandled camera model");  // unreachable: the switch is exhaustive
}

}  // namespace camera_model
