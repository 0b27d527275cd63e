// String <-> ModelType for the `model_type` key of camera files.
#include <algorithm>
#include <cctype>

#include "camera_model/camera.h"
#include "camera_model/config_file.h"

namespace camera_model {

ModelType modelTypeFromString(const std::string& name, const std::string& file_for_errors) {
  // Case-insensitive, as camera files in the wild spell the names either way.
  std::string upper = name;
  std::transform(upper.begin(), upper.end(), upper.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  if (upper == "PINHOLE") return ModelType::kPinhole;
  if (upper == "KANNALA_BRANDT") return ModelType::kKannalaBrandt;
  if (upper == "MEI") return ModelType::kMei;
  if (upper == "SCARAMUZZA") return ModelType::kScaramuzza;
  throw ConfigError(file_for_errors + ": key 'model_type': unknown camera model '" + name +
                    "' (expected PINHOLE, KANNALA_BRANDT, MEI or SCARAMUZZA)");
}

std::string modelTypeToString(ModelType type) {
  switch (type) {
    case ModelType::kPinhole:
      return "PINHOLE";
    case ModelType::kKannalaBrandt:
      return "KANNALA_BRANDT";
    case ModelType::kMei:
      return "MEI";
    case ModelType::kScaramuzza:
      return "SCARAMUZZA";
  }
  return "UNKNOWN";
}

}  // namespace camera_model
