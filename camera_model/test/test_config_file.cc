#include "camera_model/config_file.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

namespace camera_model {
namespace {

std::string writeTempYaml(const std::string& body) {
  char name[] = "/tmp/vins_config_test_XXXXXX";
  const int fd = mkstemp(name);
  EXPECT_GE(fd, 0);
  close(fd);
  std::string path = std::string(name) + ".yaml";
  std::rename(name, path.c_str());
  std::ofstream(path) << "%YAML:1.0\n" << body;
  return path;
}

// Runs `fn`, expects a ConfigError whose message names `key` and the file; prints it.
template <typename Fn>
void expectErrorNaming(Fn fn, const std::string& key, const std::string& path) {
  try {
    fn();
    FAIL() << "expected ConfigError for key " << key;
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    std::printf("  error: %s\n", msg.c_str());
    EXPECT_NE(msg.find("'" + key + "'"), std::string::npos) << msg;
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
  }
}

TEST(ConfigFile, ReadsTypedValues) {
  const std::string path = writeTempYaml(
      "an_int: 3\na_real: 0.5\nint_as_real: 2\nflag: 1\nname: \"abc\"\n"
      "mat: !!opencv-matrix\n   rows: 2\n   cols: 2\n   dt: d\n   data: [1, 2, 3, 4]\n"
      "block:\n   fx: 1.5\n");
  ConfigFile cfg(path);
  EXPECT_EQ(cfg.getInt("an_int"), 3);
  EXPECT_DOUBLE_EQ(cfg.getDouble("a_real"), 0.5);
  EXPECT_DOUBLE_EQ(cfg.getDouble("int_as_real"), 2.0);
  EXPECT_TRUE(cfg.getBool("flag"));
  EXPECT_EQ(cfg.getString("name"), "abc");
  const Eigen::MatrixXd m = cfg.getMatrix("mat", 2, 2);
  EXPECT_DOUBLE_EQ(m(0, 1), 2.0);
  EXPECT_DOUBLE_EQ(m(1, 0), 3.0);
  EXPECT_DOUBLE_EQ(cfg.getNestedDouble("block", "fx"), 1.5);
  EXPECT_EQ(cfg.getInt("absent", 7), 7);
  EXPECT_FALSE(cfg.has("absent"));
}

TEST(ConfigFile, ErrorsNameKeyAndFile) {
  const std::string path = writeTempYaml(
      "a_real: 0.5\nname: \"abc\"\nflag: 2\n"
      "mat: !!opencv-matrix\n   rows: 1\n   cols: 2\n   dt: d\n   data: [1, 2]\nblock:\n   fx: 1\n");
  ConfigFile cfg(path);
  expectErrorNaming([&] { cfg.getDouble("missing_key"); }, "missing_key", path);
  expectErrorNaming([&] { cfg.getInt("a_real"); }, "a_real", path);
  expectErrorNaming([&] { cfg.getDouble("name"); }, "name", path);
  expectErrorNaming([&] { cfg.getBool("flag"); }, "flag", path);
  expectErrorNaming([&] { cfg.getMatrix("mat", 3, 3); }, "mat", path);
  expectErrorNaming([&] { cfg.getDoubleInRange("a_real", 1.0, 2.0); }, "a_real", path);
  expectErrorNaming([&] { cfg.getNestedDouble("block", "fy"); }, "block.fy", path);
  // Present-but-malformed optional keys are errors too, not silently defaulted.
  expectErrorNaming([&] { cfg.getInt("name", 3); }, "name", path);
}

TEST(ConfigFile, MissingFileIsClearError) {
  try {
    ConfigFile cfg("/nonexistent/dir/config.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    std::printf("  error: %s\n", e.what());
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/config.yaml"), std::string::npos);
  }
}

}  // namespace
}  // namespace camera_model
