// Reading ground-truth files: EuRoC state_groundtruth_estimate0 CSV
// (`#timestamp,...` header; ns, p xyz, q wxyz, v xyz, biases) and TUM text (`t tx ty tz qx qy qz qw`).
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "benchmark_publisher/ground_truth_sample.h"

namespace benchmark_publisher {

class GroundTruthError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class GroundTruthFormat { kEurocCsv, kTum };

const char* formatName(GroundTruthFormat format);

struct GroundTruthFile {
  std::string path;
  GroundTruthFormat format = GroundTruthFormat::kTum;
  std::vector<GroundTruthSample> samples;  // strictly increasing time
  bool has_velocity = false;               // EuRoC CSV rows carry the world velocity
  // Lines that were skipped (malformed, NaN, non-unit quaternion, time not increasing):
  // the count of all, and "path:line: reason" for the first few.
  std::size_t skipped_line_count = 0;
  std::vector<std::string> skipped_line_messages;
};

// Maximum number of skipped-line messages kept (the count covers all).
constexpr std::size_t kMaxSkippedLineMessages = 5;

// Returns `path` if it exists; otherwise the same path with the other extension (.csv <-> .txt),
// so a sequence name works whichever format its ground truth comes in. Throws GroundTruthError
// naming every path tried when none exists.
std::string resolveGroundTruthPath(const std::string& path);

// Loads a ground-truth file; the format comes from the content (a comma-separated first data
// line is EuRoC CSV, else TUM). Bad lines are skipped and reported in the result. Throws
// GroundTruthError when the file cannot be read or holds no valid sample.
GroundTruthFile loadGroundTruthFile(const std::string& path);

}  // namespace benchmark_publisher
