#include "vins_estimator/offline/run_statistics.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace vins_estimator {
namespace offline {

double percentile(std::vector<double> samples, double fraction) {
  if (samples.empty()) return 0.0;
  std::sort(samples.begin(), samples.end());
  const double rank = std::clamp(fraction, 0.0, 1.0) * static_cast<double>(samples.size() - 1);
  const size_t below = static_cast<size_t>(std::floor(rank));
  const size_t above = std::min(below + 1, samples.size() - 1);
  const double w = rank - static_cast<double>(below);
  return (1.0 - w) * samples[below] + w * samples[above];
}

TimingStats summarizeTimes(const std::vector<double>& samples_ms) {
  TimingStats s;
  s.count = samples_ms.size();
  if (samples_ms.empty()) return s;
  s.mean_ms = std::accumulate(samples_ms.begin(), samples_ms.end(), 0.0) / samples_ms.size();
  s.median_ms = percentile(samples_ms, 0.5);
  s.p95_ms = percentile(samples_ms, 0.95);
  s.max_ms = *std::max_element(samples_ms.begin(), samples_ms.end());
  return s;
}

void printSummary(const RunSummary& s, std::FILE* out) {
  std::fprintf(out, "[vins_offline] summary\n");
  std::fprintf(out, "  images: %zu read, %zu skipped; feature frames: %zu; IMU samples: %zu\n",
               s.images, s.images_skipped, s.feature_frames, s.imu_samples);
  std::fprintf(out, "  frames processed: %zu; poses written: %zu; inputs dropped: %zu\n",
               s.frames_processed, s.poses_written, s.input_problems);
  if (s.first_pose_at) {
    std::fprintf(out, "  first pose at: %.2f s after the bag start\n", *s.first_pose_at);
  }
  if (s.initialized_at) {
    std::fprintf(out,
                 "  initialized at: %.2f s after the bag start (%zu initialization%s, %zu "
                 "attempts refused)\n",
                 *s.initialized_at, s.initializations, s.initializations == 1 ? "" : "s",
                 s.initialization_refusals);
  } else {
    std::fprintf(out, "  initialized at: never (%zu attempts refused)\n",
                 s.initialization_refusals);
  }
  std::fprintf(out,
               "  failure resets: %zu; input resets (IMU lost > 30 s, new streams): %zu; failed "
               "window solves: %zu\n",
               s.failure_resets, s.input_resets, s.solve_failures);
  std::fprintf(out, "  camera-IMU time offset td at the end: %.2f ms\n", 1000.0 * s.final_td);
  std::fprintf(out, "  bag: %.2f s; wall: %.2f s; real-time factor: %.2fx; CPU: %.2f s\n",
               s.bag_duration_s, s.wall_s, s.realTimeFactor(), s.cpu_s);
  std::fprintf(out,
               "  tracker ms/image: median %.2f, p95 %.2f, mean %.2f, max %.2f (%zu images, %zu of "
               "them skipped: slow motion)\n",
               s.tracker.median_ms, s.tracker.p95_ms, s.tracker.mean_ms, s.tracker.max_ms,
               s.tracker.count, s.images_not_tracked);
  std::fprintf(out,
               "  estimator ms/frame: median %.2f, p95 %.2f, mean %.2f, max %.2f (%zu frames)\n",
               s.estimator.median_ms, s.estimator.p95_ms, s.estimator.mean_ms, s.estimator.max_ms,
               s.estimator.count);
  std::fprintf(out, "  window solve ms/frame: median %.2f, p95 %.2f, max %.2f; iterations: median "
               "%.0f, p95 %.0f, max %.0f (%zu solves)\n",
               s.window_solve.median_ms, s.window_solve.p95_ms, s.window_solve.max_ms,
               s.solver_iterations.median_ms, s.solver_iterations.p95_ms,
               s.solver_iterations.max_ms, s.window_solve.count);
}

std::string RunSummary::nothingProcessedReason() const {
  if (frames_processed > 0) return "";
  return "no frame reached the estimator (" + std::to_string(images) + " images read, " +
         std::to_string(images_skipped) + " refused or not convertible, " +
         std::to_string(feature_frames) + " feature frames, " + std::to_string(imu_samples) +
         " IMU samples): see the warnings above";
}

}  // namespace offline
}  // namespace vins_estimator
