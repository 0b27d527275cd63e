#include "camera_model/config_file.h"

#include <cmath>
#include <fstream>
#include <sstream>

namespace camera_model {

ConfigFile::ConfigFile(const std::string& path) : path_(path) {
  if (!std::ifstream(path).good()) {
    throw ConfigError(path + ": config file does not exist or cannot be read");
  }
  try {
    storage_.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    throw ConfigError(path + ": not a valid OpenCV YAML file (" + e.msg + ")");
  }
  if (!storage_.isOpened()) throw ConfigError(path + ": not a valid OpenCV YAML file");
}

bool ConfigFile::has(const std::string& key) const {
  const cv::FileNode n = storage_[key];
  return !n.empty() && !n.isNone();
}

void ConfigFile::fail(const std::string& key, const std::string& message) const {
  throw ConfigError(path_ + ": key '" + key + "': " + message);
}

cv::FileNode ConfigFile::node(const std::string& key) const {
  const cv::FileNode n = storage_[key];
  if (n.empty() || n.isNone()) fail(key, "missing (required)");
  return n;
}

namespace {

// OpenCV reports integers written as "1" as INT and "1.0" as REAL; both are fine for a double.
double readNumber(const ConfigFile& cfg, const cv::FileNode& n, const std::string& key) {
  if (!n.isReal() && !n.isInt()) cfg.fail(key, "expected a number");
  const double value = static_cast<double>(n);
  if (!std::isfinite(value)) cfg.fail(key, "expected a finite number");
  return value;
}

}  // namespace

double ConfigFile::getDouble(const std::string& key) const {
  return readNumber(*this, node(key), key);
}

int ConfigFile::getInt(const std::string& key) const {
  const cv::FileNode n = node(key);
  if (!n.isInt()) fail(key, "expected an integer");
  return static_cast<int>(n);
}

bool ConfigFile::getBool(const std::string& key) const {
  const cv::FileNode n = node(key);
  if (!n.isInt()) fail(key, "expected 0 or 1");
  const int value = static_cast<int>(n);
  if (value != 0 && value != 1) fail(key, "expected 0 or 1, got " + std::to_string(value));
  return value == 1;
}

std::string ConfigFile::getString(const std::string& key) const {
  const cv::FileNode n = node(key);
  if (!n.isString()) fail(key, "expected a string");
  return static_cast<std::string>(n);
}

Eigen::MatrixXd ConfigFile::getMatrix(const std::string& key, int rows, int cols) const {
  const cv::FileNode n = node(key);
  cv::Mat m;
  try {
    n >> m;
  } catch (const cv::Exception&) {
    fail(key, "expected an !!opencv-matrix");
  }
  if (m.empty()) fail(key, "expected an !!opencv-matrix");
  if (m.rows != rows || m.cols != cols) {
    std::ostringstream msg;
    msg << "expected a " << rows << "x" << cols << " matrix, got " << m.rows << "x" << m.cols;
    fail(key, msg.str());
  }
  cv::Mat md;
  m.convertTo(md, CV_64F);
  Eigen::MatrixXd out(rows, cols);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      out(r, c) = md.at<double>(r, c);
      if (!std::isfinite(out(r, c))) fail(key, "matrix entry is not finite");
    }
  }
  return out;
}

double ConfigFile::getDouble(const std::string& key, double default_value) const {
  return has(key) ? getDouble(key) : default_value;
}
int ConfigFile::getInt(const std::string& key, int default_value) const {
  return has(key) ? getInt(key) : default_value;
}
bool ConfigFile::getBool(const std::string& key, bool default_value) const {
  return has(key) ? getBool(key) : default_value;
}
std::string ConfigFile::getString(const std::string& key,
                                  const std::string& default_value) const {
  return has(key) ? getString(key) : default_value;
}

std::string ConfigFile::getFrameId(const std::string& key, const std::string& default_value) const {
  const std::string id = getString(key, default_value);
  if (id.empty()) fail(key, "must not be empty");
  if (id.front() == '/') fail(key, "must not start with '/' (tf2 frame ids do not)");
  if (id.find_first_of(" \t\n") != std::string::npos) fail(key, "must not contain spaces");
  return id;
}

double ConfigFile::getDoubleInRange(const std::string& key, double min_value,
                                    double max_value) const {
  const double value = getDouble(key);
  if (value < min_value || value > max_value) {
    std::ostringstream msg;
    msg << "value " << value << " out of range [" << min_value << ", " << max_value << "]";
    fail(key, msg.str());
  }
  return value;
}

int ConfigFile::getIntInRange(const std::string& key, int min_value, int max_value) const {
  const int value = getInt(key);
  if (value < min_value || value > max_value) {
    std::ostringstream msg;
    msg << "value " << value << " out of range [" << min_value << ", " << max_value << "]";
    fail(key, msg.str());
  }
  return value;
}

double ConfigFile::getNestedDouble(const std::string& map_key, const std::string& key) const {
  const cv::FileNode map = node(map_key);
  const std::string full_key = map_key + "." + key;
  if (!map.isMap()) fail(map_key, "expected a map");
  const cv::FileNode n = map[key];
  if (n.empty() || n.isNone()) fail(full_key, "missing (required)");
  return readNumber(*this, n, full_key);
}

std::vector<std::string> ConfigFile::nestedKeys(const std::string& map_key) const {
  const cv::FileNode map = node(map_key);
  if (!map.isMap()) fail(map_key, "expected a map");
  std::vector<std::string> keys;
  for (const cv::String& key : map.keys()) keys.push_back(key);
  return keys;
}

}  // namespace camera_model
