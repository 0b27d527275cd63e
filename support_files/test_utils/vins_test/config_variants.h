// Test helpers shared by the packages' parameter-loader tests (header-only, gtest): read the
// real EuRoC config, write variants of it with one line changed, and check that a loader's
// error names the key and the file. Every vins_add_gtest target sees this folder.
#pragma once

#include <camera_model/config_file.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

namespace vins_test {

inline const std::string kEurocConfig =
    std::string(VINS_REPO_DIR) + "/config/euroc/euroc_config.yaml";

inline std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The EuRoC config with `line_regex` replaced by `replacement` and output_path redirected,
// written to /tmp/<file_prefix>_<name>.yaml; returns that path.
inline std::string variantConfig(const std::string& file_prefix, const std::string& name,
                                 const std::string& line_regex, const std::string& replacement,
                                 const std::string& output_path) {
  std::string text = readFile(kEurocConfig);
  text = std::regex_replace(text, std::regex("output_path: .*"),
                            "output_path: \"" + output_path + "\"");
  if (!line_regex.empty()) {
    const std::string before = text;
    text = std::regex_replace(text, std::regex(line_regex), replacement);
    EXPECT_NE(before, text) << "pattern not found: " << line_regex;
  }
  const std::string path = "/tmp/" + file_prefix + "_" + name + ".yaml";
  std::ofstream(path) << text;
  return path;
}

// `load(config)` must throw a camera_model::ConfigError naming `key` (quoted) and the file.
template <typename Loader>
void expectKeyError(const Loader& load, const std::string& config, const std::string& key) {
  try {
    load(config);
    FAIL() << "expected an error naming " << key;
  } catch (const camera_model::ConfigError& e) {
    const std::string msg = e.what();
    std::printf("  error: %s\n", msg.c_str());
    EXPECT_NE(msg.find("'" + key + "'"), std::string::npos) << msg;
    EXPECT_NE(msg.find(config), std::string::npos) << msg;
  }
}

}  // namespace vins_test
