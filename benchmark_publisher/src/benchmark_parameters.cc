#include "benchmark_publisher/benchmark_parameters.h"

#include "camera_model/config_file.h"

namespace benchmark_publisher {

BenchmarkParameters loadBenchmarkParameters(const std::string& config_path) {
  const camera_model::ConfigFile config(config_path);
  BenchmarkParameters parameters;
  parameters.alignment_mode = config.getBool("align_full_6dof", false)
                                  ? AlignmentMode::kFull6Dof
                                  : AlignmentMode::kYawAndTranslation;
  if (config.has("alignment_pose_count")) {
    parameters.alignment_pose_count = config.getIntInRange("alignment_pose_count", 1, 10000);
  }
  if (config.has("time_tolerance")) {
    parameters.time_tolerance = config.getDoubleInRange("time_tolerance", 0.0, 1.0);
    if (parameters.time_tolerance <= 0.0) config.fail("time_tolerance", "must be positive");
  }
  return parameters;
}

}  // namespace benchmark_publisher
