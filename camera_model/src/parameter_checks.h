// Validation helpers shared by the camera models' parameter structs (private to the library).
// Errors are ConfigErrors in the ConfigFile style "<source>: key '<key>': <message>", where
// <source> is the YAML file or, for parameters built in code, the struct's name.
#pragma once

#include <cmath>
#include <sstream>
#include <string>

#include "camera_model/config_file.h"

namespace camera_model {
namespace detail {

[[noreturn]] inline void failParameter(const std::string& source, const std::string& key,
                                       const std::string& message) {
  throw ConfigError(source + ": key '" + key + "': " + message);
}

inline void requireFinite(const std::string& source, const std::string& key, double value) {
  if (!std::isfinite(value)) failParameter(source, key, "expected a finite number");
}

inline void requirePositive(const std::string& source, const std::string& key, double value) {
  requireFinite(source, key, value);
  if (!(value > 0.0)) {
    std::ostringstream msg;
    msg << "must be > 0, got " << value;
    failParameter(source, key, msg.str());
  }
}

inline void requireNonNegative(const std::string& source, const std::string& key, double value) {
  requireFinite(source, key, value);
  if (value < 0.0) {
    std::ostringstream msg;
    msg << "must be >= 0, got " << value;
    failParameter(source, key, msg.str());
  }
}

inline void requireImageSize(const std::string& source, int width, int height) {
  if (width <= 0) failParameter(source, "image_width", "must be > 0, got " + std::to_string(width));
  if (height <= 0) {
    failParameter(source, "image_height", "must be > 0, got " + std::to_string(height));
  }
}

// The keys every camera file carries besides its model's parameter blocks.
struct CommonCameraKeys {
  std::string camera_name;
  int image_width = 0;
  int image_height = 0;
};

inline CommonCameraKeys readCommonCameraKeys(const ConfigFile& config) {
  CommonCameraKeys keys;
  keys.camera_name = config.getString("camera_name", "camera");
  keys.image_width = config.getInt("image_width");
  keys.image_height = config.getInt("image_height");
  return keys;
}

// The radial-tangential block `distortion_parameters` {k1, k2, p1, p2} of the PINHOLE and MEI
// models, read into and checked on any parameter struct with those four fields.
template <typename Parameters>
void readRadtanKeys(const ConfigFile& config, Parameters& params) {
  params.k1 = config.getNestedDouble("distortion_parameters", "k1");
  params.k2 = config.getNestedDouble("distortion_parameters", "k2");
  params.p1 = config.getNestedDouble("distortion_parameters", "p1");
  params.p2 = config.getNestedDouble("distortion_parameters", "p2");
}

template <typename Parameters>
void requireFiniteRadtan(const std::string& source, const Parameters& params) {
  requireFinite(source, "distortion_parameters.k1", params.k1);
  requireFinite(source, "distortion_parameters.k2", params.k2);
  requireFinite(source, "distortion_parameters.p1", params.p1);
  requireFinite(source, "distortion_parameters.p2", params.p2);
}

}  // namespace detail
}  // namespace camera_model
