// Typed, validated access to OpenCV-FileStorage YAML config files (the VINS-Mono config format).
// Every error names the key and the file, so a user knows exactly what to fix.
// Shared by all packages of the workspace: each package's parameter struct is loaded through it.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace camera_model {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ConfigFile {
 public:
  // Opens `path`; throws ConfigError if it does not exist or is not valid FileStorage YAML.
  explicit ConfigFile(const std::string& path);

  const std::string& path() const { return path_; }
  bool has(const std::string& key) const;

  // Required keys: throw ConfigError("<file>: key '<key>' ...") when missing or of the wrong type.
  double getDouble(const std::string& key) const;
  int getInt(const std::string& key) const;
  bool getBool(const std::string& key) const;  // integer 0/1 (the original's convention)
  std::string getString(const std::string& key) const;
  // `!!opencv-matrix` with exactly rows x cols entries.
  Eigen::MatrixXd getMatrix(const std::string& key, int rows, int cols) const;

  // Optional keys: the default when the key is absent; still an error when present but malformed.
  double getDouble(const std::string& key, double default_value) const;
  int getInt(const std::string& key, int default_value) const;
  bool getBool(const std::string& key, bool default_value) const;
  std::string getString(const std::string& key, const std::string& default_value) const;
  // A tf frame id (optional key): not empty, no whitespace, no leading '/' (tf2 refuses those).
  std::string getFrameId(const std::string& key, const std::string& default_value) const;

  // Range checks that produce the same style of error message.
  double getDoubleInRange(const std::string& key, double min_value, double max_value) const;
  int getIntInRange(const std::string& key, int min_value, int max_value) const;

  // Nested map access, e.g. "projection_parameters" -> "fx".
  double getNestedDouble(const std::string& map_key, const std::string& key) const;
  // The key names of the map `map_key` (e.g. to read a variable-length coefficient list).
  std::vector<std::string> nestedKeys(const std::string& map_key) const;

  // Throws ConfigError("<file>: key '<key>': <message>").
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

 private:
  cv::FileNode node(const std::string& key) const;  // throws when missing

  std::string path_;
  cv::FileStorage storage_;
};

}  // namespace camera_model
