// Helpers shared by the benchmark_publisher tests: temporary files and the shared data folder.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace benchmark_publisher {
namespace test {

inline std::string groundTruthDir() { return std::string(VINS_SHARED_DATA_DIR) + "/euroc_gt"; }

inline bool fileExists(const std::string& path) { return std::filesystem::is_regular_file(path); }

// The per-process temporary folder, deleted when the test program exits.
class TemporaryRoot {
 public:
  TemporaryRoot()
      : path_(std::filesystem::temp_directory_path() /
              ("benchmark_publisher_test_" + std::to_string(::getpid()))) {}
  ~TemporaryRoot() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Writes `content` to a file in a folder of the running test; returns its path.
inline std::string writeTemporaryFile(const std::string& name, const std::string& content) {
  static const TemporaryRoot root;
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path folder =
      root.path() / (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::create_directories(folder);
  const std::string path = (folder / name).string();
  std::ofstream(path) << content;
  return path;
}

}  // namespace test
}  // namespace benchmark_publisher
