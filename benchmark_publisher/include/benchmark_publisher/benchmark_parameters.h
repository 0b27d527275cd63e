// Parameters of the benchmark publisher, from an OpenCV-FileStorage YAML file.
#pragma once

#include <string>

#include "benchmark_publisher/frame_alignment.h"

namespace benchmark_publisher {

struct BenchmarkParameters {
  AlignmentMode alignment_mode = AlignmentMode::kYawAndTranslation;
  // Matched poses averaged into the alignment before anything is published.
  int alignment_pose_count = 10;
  // Max. distance (s) from an odometry stamp to the nearest ground-truth sample.
  double time_tolerance = 0.05;
};

// Keys (all optional, defaults above): align_full_6dof (0/1), alignment_pose_count [1, 10000],
// time_tolerance (s, (0, 1]). Throws camera_model::ConfigError naming key and file.
BenchmarkParameters loadBenchmarkParameters(const std::string& config_path);

}  // namespace benchmark_publisher
