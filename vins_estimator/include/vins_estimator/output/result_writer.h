// Writes the estimator's trajectory as vins_result_no_loop.csv in the original's format: one line
// per frame `t_ns,px,py,pz,qw,qx,qy,qz,vx,vy,vz,` (integer nanoseconds of the image stamp, then
// body position, orientation (Hamilton, w first) and velocity in the world frame with 5 decimals,
// and a trailing comma), so existing evaluation scripts read it unchanged.
#pragma once

#include <cstdint>
#include <fstream>
#include <string>

#include "vins_estimator/estimator_outputs.h"

namespace vins_estimator {

class ResultWriter {
 public:
  // Creates or truncates `path`. Throws std::runtime_error naming the path when it cannot be
  // opened for writing.
  explicit ResultWriter(const std::string& path);

  // Appends one line and flushes it, so a reader (or a killed process) sees whole lines.
  // False when the stream failed (disk full, file removed...): the caller decides how to report.
  bool write(int64_t image_stamp_ns, const BodyState& state);

  // The line write() appends, without the newline.
  static std::string formatLine(int64_t image_stamp_ns, const BodyState& state);

  const std::string& path() const { return path_; }
  size_t linesWritten() const { return lines_written_; }

 private:
  std::string path_;
  std::ofstream out_;
  size_t lines_written_ = 0;
};

}  // namespace vins_estimator
